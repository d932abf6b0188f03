#pragma once
/// @file API tokens: random, shown once, stored as SHA-256, compared in constant time.
#include <string>

namespace shakelab::server {

/// A fresh token: "slk_" + 64 hex characters from the OS random source.
std::string generate_token();
/// Lower-case hex SHA-256 of a token, the form the archive stores.
std::string hash_token(const std::string& token);
/// Constant-time equality of two strings of equal length (false on different lengths).
bool constant_time_equal(const std::string& a, const std::string& b);

}  // namespace shakelab::server

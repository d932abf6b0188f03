#pragma once
/// @file
/// Timestamps of the archive: RFC 3339 UTC text with millisecond precision, which sorts
/// lexicographically in time order.

#include <chrono>
#include <string>

namespace shakelab::storage {

/// e.g. "2026-12-14T15:53:31.123Z".
std::string to_rfc3339(std::chrono::system_clock::time_point t);

/// The current wall-clock time as RFC 3339 UTC.
std::string now_rfc3339();

}  // namespace shakelab::storage

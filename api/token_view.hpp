#pragma once
/// @file The API token as the contract shows it: names, role and times, never the token or its
/// hash (a listing must not help anyone guess one).
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace shakelab::api {

struct TokenView {
  std::int64_t id = 0;
  std::string name;
  std::string role;  ///< viewer | operator | engineer
  std::string created_at;
  std::optional<std::string> last_used_at;  ///< RFC 3339, at most a minute stale; null if never
  std::optional<std::string> revoked_at;    ///< null while the token is active
};

[[nodiscard]] nlohmann::json to_json(const TokenView& token);

}  // namespace shakelab::api

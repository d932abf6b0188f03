#pragma once
/// @file
/// API tokens, stored as the SHA-256 (64 lowercase hex digits) of the token; hashing and the
/// constant-time comparison are the server's. Not RT-safe.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage {

struct NewToken {
  std::string name;
  Role role = Role::kViewer;
  std::string hash_hex;  ///< SHA-256 of the token, 64 lowercase hex digits
  std::string created_at;
};

struct TokenRecord {
  std::int64_t id = 0;
  std::string name;
  Role role = Role::kViewer;
  std::string hash_hex;
  std::string created_at;
  std::optional<std::string> revoked_at;
  std::optional<std::string> last_used_at;  ///< RFC 3339; null when never used
};

class TokenRepository {
 public:
  explicit TokenRepository(Database& db) : db_(db) {}

  /// std::invalid_argument for a hash that is not 64 lowercase hex digits; ConstraintError
  /// for a hash already stored.
  std::int64_t insert(const NewToken& token);
  /// All tokens, revoked included, oldest first.
  std::vector<TokenRecord> list();
  /// Non-revoked tokens whose hash starts with `hash_prefix` (all of them for ""). The server
  /// compares the full hash in constant time over the candidates.
  std::vector<TokenRecord> find_candidates(std::string_view hash_prefix = {});
  /// Number of non-revoked tokens (0 on first start: the server then creates one).
  std::int64_t count_active();
  /// Marks a token revoked; false when it does not exist or was already revoked.
  bool revoke(std::int64_t id, const std::string& revoked_at);
  /// Records that a token was used at `at`; false when it does not exist.
  bool touch(std::int64_t id, const std::string& at);
  /// The token with this id, revoked or not.
  std::optional<TokenRecord> find(std::int64_t id);

 private:
  Database& db_;
};

}  // namespace shakelab::storage

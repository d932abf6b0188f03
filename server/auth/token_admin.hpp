#pragma once
/// @file The server's side of API tokens: who a bearer token is, when each token was last used,
/// listing and revocation. Not RT-safe (archive reads and writes); thread-safe.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/http/http_types.hpp"
#include "storage/token_repository.hpp"

namespace shakelab::storage {
class Archive;
}

namespace shakelab::server {

class TokenAdmin {
 public:
  /// `use_resolution`: how stale a token's last_used_at may get. Recording every request would
  /// make each one a write to the archive.
  explicit TokenAdmin(storage::Archive& archive,
                      std::chrono::seconds use_resolution = std::chrono::seconds(60));

  /// The caller a bearer token stands for (role kNone when no active token matches). Every
  /// active token is compared in full, in constant time.
  http::Caller authenticate(const std::string& token);

  /// All tokens, revoked included, oldest first.
  std::vector<storage::TokenRecord> list();
  /// One token; api::not_found when there is none.
  storage::TokenRecord get(std::int64_t id);
  /// Revokes a token; the revoked record. api::conflict when it is revoked already, or when it is
  /// the last active engineer token (nobody could then manage tokens or approve identifications
  /// without shell access to the server); api::not_found when it does not exist.
  storage::TokenRecord revoke(std::int64_t id);

 private:
  void note_use(std::int64_t id);

  storage::Archive& archive_;
  std::chrono::seconds resolution_;
  std::mutex mutex_;  ///< guards last_noted_
  std::unordered_map<std::int64_t, std::chrono::steady_clock::time_point> last_noted_;
};

}  // namespace shakelab::server

#include "server/auth/token_admin.hpp"

#include <algorithm>

#include "api/problem.hpp"
#include "server/auth/tokens.hpp"
#include "storage/archive.hpp"
#include "storage/time.hpp"

namespace shakelab::server {

TokenAdmin::TokenAdmin(storage::Archive& archive, std::chrono::seconds use_resolution)
    : archive_(archive), resolution_(use_resolution) {}

http::Caller TokenAdmin::authenticate(const std::string& token) {
  const std::string h = hash_token(token);
  http::Caller who;
  // No early exit: the time taken must say nothing about which token, if any, matched.
  for (const auto& t : archive_.tokens().find_candidates()) {
    if (constant_time_equal(t.hash_hex, h)) {
      who.name = t.name;
      who.token_id = t.id;
      who.role = t.role == storage::Role::kEngineer   ? http::Role::kEngineer
                 : t.role == storage::Role::kOperator ? http::Role::kOperator
                                                      : http::Role::kViewer;
    }
  }
  if (who.role != http::Role::kNone) note_use(who.token_id);
  return who;
}

void TokenAdmin::note_use(std::int64_t id) {
  const auto now = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(mutex_);
    auto [it, fresh] = last_noted_.try_emplace(id, now);
    if (!fresh) {
      if (now - it->second < resolution_) return;
      it->second = now;
    }
  }
  // Outside the mutex: other requests need not wait on the archive for this.
  archive_.tokens().touch(id, storage::now_rfc3339());
}

std::vector<storage::TokenRecord> TokenAdmin::list() { return archive_.tokens().list(); }

storage::TokenRecord TokenAdmin::get(std::int64_t id) {
  auto t = archive_.tokens().find(id);
  if (!t) throw api::not_found("token " + std::to_string(id) + " does not exist");
  return *t;
}

storage::TokenRecord TokenAdmin::revoke(std::int64_t id) {
  const auto t = get(id);
  if (t.revoked_at)
    throw api::conflict("token " + std::to_string(id) + " was already revoked at " + *t.revoked_at);
  if (t.role == storage::Role::kEngineer) {
    const auto all = list();
    const auto engineers = std::count_if(all.begin(), all.end(), [](const auto& x) {
      return x.role == storage::Role::kEngineer && !x.revoked_at;
    });
    if (engineers <= 1)
      throw api::conflict("token " + std::to_string(id) +
                          " is the last active engineer token; create another engineer token "
                          "first (shakelab token create --role engineer)");
  }
  if (!archive_.tokens().revoke(id, storage::now_rfc3339()))
    throw api::conflict("token " + std::to_string(id) + " was revoked meanwhile");
  std::lock_guard lock(mutex_);
  last_noted_.erase(id);
  return get(id);
}

}  // namespace shakelab::server

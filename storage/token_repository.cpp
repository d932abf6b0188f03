#include "storage/token_repository.hpp"

#include <algorithm>
#include <stdexcept>

namespace shakelab::storage {

namespace {

bool is_lower_hex(std::string_view s) {
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::vector<TokenRecord> read_tokens(Statement& s) {
  std::vector<TokenRecord> out;
  while (s.step()) {
    out.push_back({s.column_int64(0), s.column_text(1), parse_role(s.column_text(2)),
                   s.column_text(3), s.column_text(4), s.column_optional_text(5),
                   s.column_optional_text(6)});
  }
  return out;
}

}  // namespace

std::int64_t TokenRepository::insert(const NewToken& token) {
  if (token.hash_hex.size() != 64 || !is_lower_hex(token.hash_hex)) {
    throw std::invalid_argument("token hash must be 64 lowercase hex digits (SHA-256), got " +
                                std::to_string(token.hash_hex.size()) + " characters");
  }
  auto lock = db_.lock();
  auto s = db_.prepare(
      "INSERT INTO api_tokens (name, role, hash, created_at) VALUES (?, ?, ?, ?) RETURNING id");
  return s.bind(1, token.name)
      .bind(2, to_string(token.role))
      .bind(3, token.hash_hex)
      .bind(4, token.created_at)
      .run_returning_id();
}

std::vector<TokenRecord> TokenRepository::list() {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT id, name, role, hash, created_at, revoked_at, last_used_at FROM api_tokens ORDER BY "
      "id");
  return read_tokens(s);
}

std::vector<TokenRecord> TokenRepository::find_candidates(std::string_view hash_prefix) {
  if (!is_lower_hex(hash_prefix) || hash_prefix.size() > 64) {
    throw std::invalid_argument("token hash prefix must be lowercase hex, at most 64 digits");
  }
  auto lock = db_.lock();
  // substr rather than LIKE/GLOB: the prefix is hex, but no pattern semantics are wanted.
  auto s = db_.prepare(
      "SELECT id, name, role, hash, created_at, revoked_at, last_used_at FROM api_tokens "
      "WHERE revoked_at IS NULL AND substr(hash, 1, length(?1)) = ?1 ORDER BY id");
  s.bind(1, hash_prefix);
  return read_tokens(s);
}

std::int64_t TokenRepository::count_active() {
  auto lock = db_.lock();
  auto s = db_.prepare("SELECT count(*) FROM api_tokens WHERE revoked_at IS NULL");
  s.step();
  return s.column_int64(0);
}

bool TokenRepository::revoke(std::int64_t id, const std::string& revoked_at) {
  auto lock = db_.lock();
  auto s = db_.prepare("UPDATE api_tokens SET revoked_at = ? WHERE id = ? AND revoked_at IS NULL");
  s.bind(1, revoked_at).bind(2, id).run();
  return db_.changes() > 0;
}

bool TokenRepository::touch(std::int64_t id, const std::string& at) {
  auto lock = db_.lock();
  auto s = db_.prepare("UPDATE api_tokens SET last_used_at = ? WHERE id = ?");
  s.bind(1, at).bind(2, id).run();
  return db_.changes() > 0;
}

std::optional<TokenRecord> TokenRepository::find(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT id, name, role, hash, created_at, revoked_at, last_used_at FROM api_tokens "
      "WHERE id = ?");
  s.bind(1, id);
  auto found = read_tokens(s);
  if (found.empty()) return std::nullopt;
  return found.front();
}

}  // namespace shakelab::storage

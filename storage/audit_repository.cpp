#include "storage/audit_repository.hpp"

#include <algorithm>

namespace shakelab::storage {
namespace {

/// At most `max` bytes, never splitting a UTF-8 sequence (continuation bytes are 10xxxxxx).
void cut(std::string& s, std::size_t max) {
  if (s.size() <= max) return;
  std::size_t n = max;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  s.resize(n);
  s += "...";
}

}  // namespace

std::optional<std::int64_t> AuditRepository::append_bounded(
    AuditEntry e, std::chrono::steady_clock::time_point now) {
  std::uint64_t unreported = 0;
  {
    std::lock_guard lk(bucket_mu_);
    if (tokens_ < 0.0) {
      tokens_ = bounds_.burst_rows;
    } else {
      const double dt = std::chrono::duration<double>(now - refilled_).count();
      tokens_ = std::min(bounds_.burst_rows, tokens_ + std::max(0.0, dt) * bounds_.rows_per_s);
    }
    refilled_ = now;
    if (tokens_ < 1.0) {
      ++left_out_;
      ++left_out_unreported_;
      return std::nullopt;
    }
    tokens_ -= 1.0;
    unreported = left_out_unreported_;
    left_out_unreported_ = 0;
  }
  cut(e.action, bounds_.max_text_bytes);
  cut(e.target, bounds_.max_text_bytes);
  cut(e.detail, bounds_.max_text_bytes);
  cut(e.actor, 64);
  if (unreported > 0)
    e.detail +=
        " (+" + std::to_string(unreported) + " unauthenticated refused call(s) not recorded)";
  return append(e);
}

std::uint64_t AuditRepository::left_out() const {
  std::lock_guard lk(bucket_mu_);
  return left_out_;
}

std::int64_t AuditRepository::append(const AuditEntry& e) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "INSERT INTO audit_log (at, actor, role, action, target, outcome, detail, table_name) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
  return s.bind(1, e.at)
      .bind(2, e.actor)
      .bind(3, e.role)
      .bind(4, e.action)
      .bind(5, e.target)
      .bind(6, e.outcome)
      .bind(7, e.detail)
      .bind(8, table_)
      .run_returning_id();
}

std::vector<AuditEntry> AuditRepository::list(const Page& page, const AuditFilter& filter) {
  validate(page);
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT id, at, actor, role, action, target, outcome, detail FROM audit_log "
      "WHERE (?1 IS NULL OR actor = ?1) ORDER BY id DESC LIMIT ?2 OFFSET ?3");
  s.bind(1, filter.actor).bind(2, page.limit).bind(3, page.offset);
  std::vector<AuditEntry> out;
  while (s.step()) {
    out.push_back({s.column_int64(0), s.column_text(1), s.column_text(2), s.column_text(3),
                   s.column_text(4), s.column_text(5), static_cast<int>(s.column_int64(6)),
                   s.column_text(7)});
  }
  return out;
}

std::int64_t AuditRepository::count(const AuditFilter& filter) {
  auto lock = db_.lock();
  auto s = db_.prepare("SELECT count(*) FROM audit_log WHERE (?1 IS NULL OR actor = ?1)");
  s.bind(1, filter.actor);
  s.step();
  return s.column_int64(0);
}

}  // namespace shakelab::storage

#include "storage/audit_repository.hpp"

namespace shakelab::storage {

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

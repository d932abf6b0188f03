#include "storage/spec_repository.hpp"

#include "storage/errors.hpp"
#include "storage/ownership.hpp"

namespace shakelab::storage {

namespace {

constexpr const char* kColumns =
    "SELECT id, table_name, name, created_at, created_by, reference_kind, controller_kind, "
    "summary";

SpecRecord read_spec(const Statement& s, bool with_document) {
  SpecRecord r;
  r.id = s.column_int64(0);
  r.table_name = s.column_text(1);
  r.name = s.column_text(2);
  r.created_at = s.column_text(3);
  r.created_by = s.column_text(4);
  r.reference_kind = s.column_text(5);
  r.controller_kind = s.column_text(6);
  r.summary = s.column_text(7);
  if (with_document) r.document = s.column_text(8);
  return r;
}

}  // namespace

std::int64_t SpecRepository::insert(const NewSpec& spec) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "INSERT INTO specs (table_name, name, created_at, created_by, reference_kind, "
      "controller_kind, document, summary) VALUES (?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
  return s.bind(1, table_)
      .bind(2, spec.name)
      .bind(3, spec.created_at)
      .bind(4, spec.created_by)
      .bind(5, spec.reference_kind)
      .bind(6, spec.controller_kind)
      .bind(7, spec.document)
      .bind(8, spec.summary)
      .run_returning_id();
}

std::optional<SpecRecord> SpecRepository::get(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kColumns) + ", document FROM specs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_spec(s, true);
}

std::vector<SpecRecord> SpecRepository::list(const Page& page, SpecFields fields,
                                             const TableSelector& table) {
  validate(page);
  const bool full = fields == SpecFields::kFull;
  const auto scope = detail::table_param(table, table_);
  auto lock = db_.lock();
  // Two statements rather than one with a NULLed column: an unselected column's overflow
  // pages (TOAST in PostgreSQL) are not read at all, which is the point of kSummary.
  // The table condition only when there is one, so that specs_by_table serves it.
  auto s =
      db_.prepare(std::string(kColumns) + (full ? ", document" : "") + " FROM specs " +
                  (scope ? "WHERE table_name = ? " : "") + "ORDER BY id DESC LIMIT ? OFFSET ?");
  int i = 1;
  if (scope) s.bind(i++, *scope);
  s.bind(i, page.limit).bind(i + 1, page.offset);
  std::vector<SpecRecord> out;
  while (s.step()) out.push_back(read_spec(s, full));
  return out;
}

std::int64_t SpecRepository::count(const TableSelector& table) {
  const auto scope = detail::table_param(table, table_);
  auto lock = db_.lock();
  auto s = db_.prepare(scope ? "SELECT count(*) FROM specs WHERE table_name = ?"
                             : "SELECT count(*) FROM specs");
  if (scope) s.bind(1, *scope);
  s.step();
  return s.column_int64(0);
}

DeleteResult SpecRepository::remove(std::int64_t id) {
  auto lock = db_.lock();
  try {
    detail::require_own(detail::owner_of(db_, "specs", id, "spec " + std::to_string(id)), table_,
                        "spec " + std::to_string(id));
  } catch (const NotFound&) {
    return DeleteResult::kNotFound;
  }
  auto s = db_.prepare("DELETE FROM specs WHERE id = ? AND table_name = ?");
  s.bind(1, id).bind(2, table_);
  try {
    s.run();
  } catch (const ConstraintError& e) {
    if (e.kind() == ConstraintError::Kind::kForeignKey) return DeleteResult::kInUse;
    throw;
  }
  return db_.changes() > 0 ? DeleteResult::kDeleted : DeleteResult::kNotFound;
}

}  // namespace shakelab::storage

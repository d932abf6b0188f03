#include "storage/spec_repository.hpp"

#include <sqlite3.h>

#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

SpecRecord read_spec(const Statement& s, bool with_document) {
  SpecRecord r;
  r.id = s.column_int64(0);
  r.name = s.column_text(1);
  r.created_at = s.column_text(2);
  r.created_by = s.column_text(3);
  r.reference_kind = s.column_text(4);
  r.controller_kind = s.column_text(5);
  r.summary = s.column_text(6);
  if (with_document) r.document = s.column_text(7);
  return r;
}

}  // namespace

std::int64_t SpecRepository::insert(const NewSpec& spec) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "INSERT INTO specs (name, created_at, created_by, reference_kind, controller_kind, "
      "document, summary) VALUES (?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, spec.name)
      .bind(2, spec.created_at)
      .bind(3, spec.created_by)
      .bind(4, spec.reference_kind)
      .bind(5, spec.controller_kind)
      .bind(6, spec.document)
      .bind(7, spec.summary)
      .run();
  return db_.last_insert_rowid();
}

std::optional<SpecRecord> SpecRepository::get(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT id, name, created_at, created_by, reference_kind, controller_kind, summary, "
      "document FROM specs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_spec(s, true);
}

std::vector<SpecRecord> SpecRepository::list(const Page& page, SpecFields fields) {
  validate(page);
  const bool full = fields == SpecFields::kFull;
  auto lock = db_.lock();
  // Two statements rather than one with a NULLed column: SQLite reads an unselected column's
  // overflow pages not at all, which is the point of kSummary.
  auto s = db_.prepare(full ? "SELECT id, name, created_at, created_by, reference_kind, "
                              "controller_kind, summary, document FROM specs "
                              "ORDER BY id DESC LIMIT ? OFFSET ?"
                            : "SELECT id, name, created_at, created_by, reference_kind, "
                              "controller_kind, summary FROM specs "
                              "ORDER BY id DESC LIMIT ? OFFSET ?");
  s.bind(1, page.limit).bind(2, page.offset);
  std::vector<SpecRecord> out;
  while (s.step()) out.push_back(read_spec(s, full));
  return out;
}

std::int64_t SpecRepository::count() {
  auto lock = db_.lock();
  auto s = db_.prepare("SELECT count(*) FROM specs");
  s.step();
  return s.column_int64(0);
}

DeleteResult SpecRepository::remove(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare("DELETE FROM specs WHERE id = ?");
  s.bind(1, id);
  try {
    s.run();
  } catch (const ConstraintError& e) {
    // An ON DELETE RESTRICT action fails with SQLITE_CONSTRAINT_TRIGGER (SQLite implements
    // FK actions as triggers); a plain deferred/immediate FK check with ..._FOREIGNKEY.
    if (e.sqlite_code() == SQLITE_CONSTRAINT_FOREIGNKEY ||
        e.sqlite_code() == SQLITE_CONSTRAINT_TRIGGER) {
      return DeleteResult::kInUse;
    }
    throw;
  }
  return db_.changes() > 0 ? DeleteResult::kDeleted : DeleteResult::kNotFound;
}

}  // namespace shakelab::storage

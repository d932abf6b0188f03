// The archive's consistency check and the fleet's tables: queries over every table of the
// archive that no single repository owns.
#include <algorithm>

#include "storage/archive.hpp"
#include "storage/blob.hpp"
#include "storage/errors.hpp"
#include "storage/signal_codec.hpp"

namespace shakelab::storage {

namespace {

struct CrossCheck {
  const char* problem;  // "N <problem>"
  const char* count_sql;
};

// The foreign keys of the schema say most of this already; a check that does not rely on them
// still finds an archive restored or copied without them, or edited by hand.
constexpr CrossCheck kCrossChecks[] = {
    {"runs whose spec is missing",
     "SELECT count(*) FROM runs WHERE spec_id NOT IN (SELECT id FROM specs)"},
    {"runs whose identification is missing",
     "SELECT count(*) FROM runs WHERE identification_id IS NOT NULL AND identification_id NOT IN "
     "(SELECT id FROM identifications)"},
    {"signals of a missing run",
     "SELECT count(*) FROM run_signals WHERE run_id NOT IN (SELECT id FROM runs)"},
    {"signals left of runs whose signals were deleted",
     "SELECT count(*) FROM run_signals s JOIN runs r ON r.id = s.run_id "
     "WHERE r.signals_deleted_at IS NOT NULL"},
    {"signals whose stored_bytes differs from the size of their data",
     "SELECT count(*) FROM run_signals WHERE stored_bytes <> length(data)"},
    {"spectra of a missing identification",
     "SELECT count(*) FROM identification_spectra WHERE identification_id NOT IN "
     "(SELECT id FROM identifications)"},
    {"approvals of a missing identification",
     "SELECT count(*) FROM identification_approvals WHERE identification_id NOT IN "
     "(SELECT id FROM identifications)"},
    {"tables with more than one current approval",
     "SELECT count(*) FROM (SELECT table_name FROM identification_approvals "
     "WHERE superseded_at IS NULL GROUP BY table_name HAVING count(*) > 1) AS t"},
};

void decode_all(Database& db, std::vector<std::string>& problems) {
  {
    auto s = db.prepare("SELECT run_id, name, codec, samples, data FROM run_signals");
    while (s.step()) {
      try {
        (void)decode_signal(s.column_text(2), s.column_blob(4), s.column_int64(3));
      } catch (const std::exception& e) {
        problems.push_back("run " + s.column_text(0) + " signal " + s.column_text(1) +
                           " does not decode: " + e.what());
      }
    }
  }
  auto s = db.prepare("SELECT identification_id, name, kind, data FROM identification_spectra");
  while (s.step()) {
    const auto bytes = s.column_blob(3);
    const std::size_t unit = s.column_text(2) == "complex" ? 16 : 8;
    if (bytes.size() % unit != 0) {
      problems.push_back("identification " + s.column_text(0) + " spectrum " + s.column_text(1) +
                         ": " + std::to_string(bytes.size()) + " bytes are not whole values");
    }
  }
}

}  // namespace

std::string Archive::integrity_check(IntegrityDepth depth) {
  std::vector<std::string> problems;
  const std::string backend = db_->integrity_check();
  if (backend != "ok") problems.push_back(backend);
  {
    auto lock = db_->lock();
    for (const auto& check : kCrossChecks) {
      auto s = db_->prepare(check.count_sql);
      s.step();
      if (const auto n = s.column_int64(0); n > 0) {
        problems.push_back(std::to_string(n) + " " + check.problem);
      }
    }
    if (depth == IntegrityDepth::kFull) decode_all(*db_, problems);
  }
  if (problems.empty()) return "ok";
  std::string out;
  for (const auto& p : problems) out += (out.empty() ? "" : "\n") + p;
  return out;
}

std::vector<TableSummary> Archive::tables() {
  auto lock = db_->lock();
  // Each branch is one pass over a (table_name, id) index; sum() of counts is numeric on
  // PostgreSQL, hence the casts.
  auto s = db_->prepare(
      "SELECT table_name, CAST(sum(specs) AS BIGINT), CAST(sum(idents) AS BIGINT), "
      "CAST(sum(runs) AS BIGINT), max(last_at) FROM ("
      "SELECT table_name, count(*) AS specs, 0 AS idents, 0 AS runs, max(created_at) AS last_at "
      "FROM specs GROUP BY table_name "
      "UNION ALL SELECT table_name, 0, count(*), 0, max(created_at) FROM identifications "
      "GROUP BY table_name "
      "UNION ALL SELECT table_name, 0, 0, count(*), max(created_at) FROM runs "
      "GROUP BY table_name) AS t GROUP BY table_name");
  std::vector<TableSummary> out;
  while (s.step()) {
    TableSummary t;
    t.name = s.column_text(0);
    t.specs = s.column_int64(1);
    t.identifications = s.column_int64(2);
    t.runs = s.column_int64(3);
    if (!s.column_is_null(4)) t.last_activity_at = s.column_text(4);
    out.push_back(std::move(t));
  }
  const bool own =
      std::any_of(out.begin(), out.end(), [&](const TableSummary& t) { return t.name == table_; });
  if (!own) out.push_back(TableSummary{table_, 0, 0, 0, std::nullopt});
  // By name, byte-wise: the same order from both backends, whatever the database's collation.
  std::sort(out.begin(), out.end(),
            [](const TableSummary& a, const TableSummary& b) { return a.name < b.name; });
  return out;
}

}  // namespace shakelab::storage

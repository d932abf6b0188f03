// Archive copy between backends: every row of every table arrives (ids, compressed signals,
// spectra, approvals, audit, tokens, a pruned run), counts and checksums agree, the copy goes
// SQLite -> backend -> SQLite unchanged, new ids continue after the copied ones, a non-empty
// destination is refused untouched, and no schema column is left out of the copy.

#include <gtest/gtest.h>

#include <set>

#include "storage/archive.hpp"
#include "storage/archive_copy.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class ArchiveCopy : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(ArchiveCopy);

void populate(const std::string& url) {
  for (const char* table : {"east", "west"}) {
    Archive a(url, table);
    const auto spec = a.specs().insert(testing::sample_spec(std::string("s-") + table));
    const auto ident = a.identifications().insert({"{}", "t0", "carol"});
    a.identifications().mark_running(ident, "t1");
    IdentificationResult result{"t2", R"({"area_m2":0.0059})", "{}", {}};
    result.spectra.real["freq_hz"] = {0.0, 0.5, 1.0};
    result.spectra.complex["frf"] = {{1.0, -0.0}, {0.5, 0.25}, {-1e-300, 3.0}};
    a.identifications().complete(ident, result);
    a.identifications().approve(ident, "eve", "t3");
    std::vector<double> x(5000);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.01 * static_cast<double>(i));
    for (int i = 0; i < 3; ++i) {
      const auto run = a.runs().insert(testing::sample_run(spec, ident));
      RunResult r = testing::outcome(RunStatus::kAborted, "2026-01-0" + std::to_string(i + 1));
      r.abort_time_s = 1.25;
      a.runs().finish(run, r, std::vector<Signal>{{"a", 1e-4, x}, {"u", 2e-4, {1.0, -0.0}}});
    }
    a.runs().remove_signals(a.runs().list({}, {1, 0})[0].id, "t9");
    a.audit().append({0, "t", "eve", "engineer", "POST /x", "runs/1", 201, "d"});
  }
  Archive a(url);
  a.tokens().insert({"first-start", Role::kEngineer, std::string(64, 'a'), "t"});
}

TEST_P(ArchiveCopy, SqliteToBackendAndBackVerified) {
  testing::TempDir dir;
  const std::string source = "sqlite://" + dir.file("source.db");
  populate(source);
  auto src = open_database(source);
  const auto original = checksum_archive(*src);

  auto dst = open_database(url());
  const auto there = copy_archive(*src, *dst);
  EXPECT_TRUE(there.verified());
  EXPECT_EQ(there.source, original);
  EXPECT_EQ(there.destination, original);
  std::int64_t rows = 0;
  for (const auto& t : there.destination) rows += t.rows;
  EXPECT_EQ(rows, 2 * (1 + 1 + 2 + 1 + 3 + 4 + 1) + 1);  // run_signals: 3 runs x 2, one pruned

  {  // Readable through the repositories, values and ids intact.
    Archive copied(url(), "west");
    const auto runs = copied.runs().list({}, {10, 0});
    ASSERT_EQ(runs.size(), 3u);
    EXPECT_EQ(runs[0].abort_time_s, 1.25);
    EXPECT_TRUE(runs[0].signals_deleted_at.has_value());
    const auto sig = copied.runs().get_signals(runs[1].id);
    ASSERT_EQ(sig.size(), 2u);
    EXPECT_EQ(sig[0].samples[10], std::sin(0.1));
    EXPECT_TRUE(std::signbit(sig[1].samples[1]));
    EXPECT_EQ(copied.identifications().approved_id(), runs[0].identification_id);
    EXPECT_EQ(copied.identifications().get_spectra(*runs[0].identification_id).complex.at("frf")[2],
              std::complex<double>(-1e-300, 3.0));
    // New ids continue after the copied ones.
    const auto max_id = copied.runs().list({std::nullopt, std::nullopt, "*"}, {1, 0})[0].id;
    EXPECT_GT(copied.runs().insert(testing::sample_run(runs[0].spec_id)), max_id);
    copied.audit().append({0, "t", "x", "viewer", "GET", "t", 200, ""});
  }

  // And back into a fresh SQLite file: the same archive as at first (plus the two new rows).
  const std::string back_url = "sqlite://" + dir.file("back.db");
  auto back = open_database(back_url);
  const auto report = copy_archive(*dst, *back);
  EXPECT_TRUE(report.verified());
  for (std::size_t i = 0; i < original.size(); ++i) {
    if (original[i].table == "runs" || original[i].table == "audit_log") {
      EXPECT_EQ(report.destination[i].rows, original[i].rows + 1) << original[i].table;
    } else {
      EXPECT_EQ(report.destination[i], original[i]) << original[i].table;
    }
  }
}

TEST_P(ArchiveCopy, RefusesANonEmptyDestinationAndTheSameDatabase) {
  testing::TempDir dir;
  const std::string source = "sqlite://" + dir.file("source.db");
  populate(source);
  auto src = open_database(source);
  {
    Archive existing(url());
    existing.specs().insert(testing::sample_spec("already here"));
  }
  auto dst = open_database(url());
  EXPECT_THROW(copy_archive(*src, *dst), Conflict);
  Archive after(url());
  EXPECT_EQ(after.specs().count("*"), 1);
  auto same = open_database(source);
  EXPECT_THROW(copy_archive(*src, *same), std::invalid_argument);
}

TEST_P(ArchiveCopy, CopiesEveryColumnOfTheSchema) {
  Archive archive(private_url());
  auto& db = archive.database();
  auto lock = db.lock();
  std::set<std::string> schema_tables;
  {
    auto s = db.dialect() == Dialect::kSqlite
                 ? db.prepare(
                       "SELECT name FROM sqlite_schema WHERE type = 'table' "
                       "AND name NOT LIKE 'sqlite_%'")
                 : db.prepare(
                       "SELECT tablename FROM pg_tables WHERE schemaname = current_schema() "
                       "AND tablename <> 'shakelab_schema_version'");
    while (s.step()) schema_tables.insert(s.column_text(0));
  }
  std::set<std::string> copied_tables;
  for (const auto& [table, columns] : copied_columns()) {
    copied_tables.insert(table);
    std::set<std::string> schema;
    auto s = db.dialect() == Dialect::kSqlite
                 ? db.prepare("SELECT name FROM pragma_table_info(?)")
                 : db.prepare(
                       "SELECT column_name FROM information_schema.columns "
                       "WHERE table_schema = current_schema() AND table_name = ?");
    s.bind(1, table);
    while (s.step()) schema.insert(s.column_text(0));
    EXPECT_EQ(std::set<std::string>(columns.begin(), columns.end()), schema) << table;
  }
  EXPECT_EQ(copied_tables, schema_tables);
}

}  // namespace
}  // namespace shakelab::storage

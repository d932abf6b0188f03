// Migrations: both dialects have the same numbered files; an empty database is upgraded step
// by step, re-opening applies nothing, a failing migration rolls back to the last good version,
// bad migration lists are refused, an archive of schema 2 keeps its records (as table-1's)
// through the fleet migration, and servers migrating one archive at once apply each step once.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage/migrations.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

// Tables (type "table") or indexes (type "index") of the archive's schema.
std::set<std::string> objects(Database& db, const std::string& type) {
  auto lock = db.lock();
  std::set<std::string> out;
  if (db.dialect() == Dialect::kSqlite) {
    auto s =
        db.prepare("SELECT name FROM sqlite_schema WHERE type = ? AND name NOT LIKE 'sqlite_%'");
    s.bind(1, type);
    while (s.step()) out.insert(s.column_text(0));
    return out;
  }
  auto s = db.prepare(
      "SELECT c.relname FROM pg_class c JOIN pg_namespace n ON n.oid = c.relnamespace "
      "WHERE n.nspname = current_schema() AND c.relkind = ? "
      "AND c.relname <> 'shakelab_schema_version' AND c.relname NOT LIKE '%_pkey' "
      "AND c.relname NOT LIKE '%_key'");
  s.bind(1, type == "table" ? "r" : "i");
  while (s.step()) out.insert(s.column_text(0));
  return out;
}

class Migrations : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(Migrations);

TEST(MigrationFiles, BothDialectsHaveTheSameNumberedFiles) {
  const auto sqlite = embedded_migrations(Dialect::kSqlite);
  const auto postgres = embedded_migrations(Dialect::kPostgres);
  ASSERT_GE(sqlite.size(), 3u);
  ASSERT_EQ(sqlite.size(), postgres.size());
  for (std::size_t i = 0; i < sqlite.size(); ++i) {
    EXPECT_EQ(sqlite[i].version, static_cast<int>(i) + 1) << sqlite[i].name;
    EXPECT_EQ(sqlite[i].name, postgres[i].name);
    EXPECT_FALSE(sqlite[i].sql.empty());
    EXPECT_FALSE(postgres[i].sql.empty());
  }
  EXPECT_EQ(latest_schema_version(), static_cast<int>(sqlite.size()));
  EXPECT_EQ(sqlite[0].name, "001_init.sql");
}

TEST_P(Migrations, UpgradesEmptyDatabaseStepByStep) {
  auto db_ptr = open_database(private_url());
  Database& db = *db_ptr;
  const auto migrations = embedded_migrations(db.dialect());
  EXPECT_EQ(schema_version(db), 0);
  EXPECT_TRUE(objects(db, "table").empty());

  EXPECT_EQ(migrate(db, migrations, 1), 1);
  EXPECT_EQ(schema_version(db), 1);
  const std::set<std::string> tables{"specs",
                                     "identifications",
                                     "identification_spectra",
                                     "identification_approvals",
                                     "runs",
                                     "run_signals",
                                     "audit_log",
                                     "api_tokens"};
  EXPECT_EQ(objects(db, "table"), tables);
  EXPECT_EQ(objects(db, "index").count("runs_by_spec"), 0u);  // belongs to version 2

  EXPECT_EQ(migrate(db, migrations, 2), 1);
  EXPECT_EQ(schema_version(db), 2);
  EXPECT_EQ(objects(db, "index").count("runs_by_spec"), 1u);
  EXPECT_EQ(objects(db, "index").count("runs_by_table"), 0u);  // version 3

  EXPECT_EQ(migrate(db, migrations, 3), 1);
  EXPECT_EQ(objects(db, "index").count("runs_by_table"), 1u);
  EXPECT_EQ(objects(db, "index").count("identification_approvals_one_current"), 0u);

  // To the latest, then nothing left to do.
  migrate(db);
  EXPECT_EQ(schema_version(db), latest_schema_version());
  EXPECT_EQ(migrate(db), 0);
}

TEST_P(Migrations, ArchiveOfSchema2KeepsItsRecordsAsTable1) {
  {
    auto db = open_database(url());
    migrate(*db, embedded_migrations(db->dialect()), 2);
    auto lock = db->lock();
    db->exec(
        "INSERT INTO specs (id, name, created_at, created_by, reference_kind, controller_kind, "
        "document) VALUES (7, 'old', 't', 'alice', 'random', 'fl_tvc', '{}')");
    db->exec(
        "INSERT INTO runs (id, spec_id, status, level_db, request, created_at, created_by) "
        "VALUES (9, 7, 'completed', 0, '{}', 't', 'bob')");
    auto s = db->prepare(
        "INSERT INTO run_signals (run_id, name, dt_s, samples, data) VALUES (9, 'a', 0.0001, 2, "
        "?)");
    const std::vector<double> two{1.5, -0.0};
    std::vector<std::byte> raw(16);
    std::memcpy(raw.data(), two.data(), 16);  // little-endian host, as the old format
    s.bind_blob(1, raw).run();
  }
  Archive archive(url());  // the default table name: table-1
  EXPECT_EQ(archive.specs().get(7)->table_name, "table-1");
  EXPECT_EQ(archive.runs().count(), 1);
  const auto info = archive.runs().signal_info(9);
  ASSERT_EQ(info.size(), 1u);
  EXPECT_EQ(info[0].codec, "f64le");
  EXPECT_EQ(info[0].stored_bytes, 16);
  const auto signals = archive.runs().get_signals(9);
  ASSERT_EQ(signals.size(), 1u);
  EXPECT_EQ(signals[0].samples, (std::vector<double>{1.5, -0.0}));
  EXPECT_TRUE(std::signbit(signals[0].samples[1]));
}

TEST_P(Migrations, Schema5LetsAnIdentificationEndAbortedAndKeepsEveryReference) {
  {
    auto db = open_database(url());
    migrate(*db, embedded_migrations(db->dialect()), 4);
    auto lock = db->lock();
    db->exec(
        "INSERT INTO specs (id, name, created_at, created_by, reference_kind, controller_kind, "
        "document) VALUES (7, 'old', 't', 'alice', 'random', 'fl_tvc', '{}')");
    db->exec(
        "INSERT INTO identifications (id, status, request, created_at, created_by, table_name) "
        "VALUES (3, 'completed', '{}', 't', 'carol', 'north'), "
        "(4, 'failed', '{}', 't', 'carol', 'north')");
    db->exec(
        "INSERT INTO identification_spectra (identification_id, name, kind, data) "
        "VALUES (3, 'freq_hz', 'real', 'xx')");
    db->exec(
        "INSERT INTO identification_approvals (identification_id, approved_by, approved_at, "
        "table_name) VALUES (3, 'erin', 't', 'north')");
    db->exec(
        "INSERT INTO runs (id, spec_id, identification_id, status, level_db, request, "
        "created_at, created_by) VALUES (9, 7, 3, 'completed', 0, '{}', 't', 'bob')");
    // Before version 5 the archive has no aborted identification.
    EXPECT_THROW(db->exec("UPDATE identifications SET status = 'aborted' WHERE id = 4"),
                 StorageError);
    migrate(*db, embedded_migrations(db->dialect()), 5);
  }
  Archive archive(url(), "north");
  // The rebuilt table kept its rows, and nothing that refers to it was dropped with it.
  const auto three = archive.identifications().get(3);
  ASSERT_TRUE(three.has_value());
  EXPECT_EQ(three->status, IdentificationStatus::kCompleted);
  EXPECT_EQ(three->table_name, "north");
  EXPECT_EQ(archive.identifications().approved_id(), 3);
  EXPECT_EQ(archive.runs().get(9)->identification_id, 3);
  auto& db = archive.database();
  {
    auto lock = db.lock();
    auto s = db.prepare("SELECT count(*) FROM identification_spectra WHERE identification_id = 3");
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.column_int64(0), 1);
  }
  // References are enforced again: a spectrum of no identification is refused.
  EXPECT_THROW(db.exec("INSERT INTO identification_spectra (identification_id, name, kind, data) "
                       "VALUES (99, 'x', 'real', 'xx')"),
               StorageError);
  // And an operator's abort is archived as such.
  NewIdentification ni;
  ni.request = "{}";
  ni.created_at = "t";
  ni.created_by = "carol";
  const auto id = archive.identifications().insert(ni);
  archive.identifications().mark_running(id, "t");
  archive.identifications().fail(id, "t", "aborted by operator at 1.000 s",
                                 IdentificationStatus::kAborted);
  EXPECT_EQ(archive.identifications().get(id)->status, IdentificationStatus::kAborted);
}

TEST_P(Migrations, ReopeningIsIdempotentAndKeepsData) {
  std::int64_t spec_id = 0;
  {
    Archive archive(url());
    EXPECT_EQ(schema_version(archive.database()), latest_schema_version());
    spec_id = archive.specs().insert(testing::sample_spec());
  }
  {
    Archive archive(url());  // migrates again: must apply nothing and lose nothing
    EXPECT_EQ(migrate(archive.database()), 0);
    EXPECT_EQ(schema_version(archive.database()), latest_schema_version());
    ASSERT_TRUE(archive.specs().get(spec_id).has_value());
    EXPECT_EQ(archive.specs().count(), 1);
  }
}

TEST_P(Migrations, ServersMigratingAtOnceApplyEachStepOnce) {
  constexpr int kServers = 4;
  std::vector<int> applied(kServers, -1);
  std::vector<std::thread> threads;
  for (int i = 0; i < kServers; ++i) {
    threads.emplace_back([&, i] {
      auto db = open_database(url());
      applied[static_cast<std::size_t>(i)] = migrate(*db);
    });
  }
  for (auto& t : threads) t.join();
  int total = 0;
  for (int a : applied) total += a;
  EXPECT_EQ(total, latest_schema_version());
  Archive archive(url());
  EXPECT_EQ(schema_version(archive.database()), latest_schema_version());
}

TEST_P(Migrations, FailingMigrationRollsBackToLastGoodVersion) {
  const Migration migrations[] = {
      {1, "001_a.sql", "CREATE TABLE a (x INTEGER);"},
      // The first statement succeeds, the second fails: neither may remain.
      {2, "002_b.sql", "CREATE TABLE b (x INTEGER); INSERT INTO missing_table VALUES (1);"},
  };
  auto db_ptr = open_database(private_url());
  Database& db = *db_ptr;
  try {
    migrate(db, migrations);
    FAIL() << "expected StorageError";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("002_b.sql"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing_table"), std::string::npos) << e.what();
  }
  EXPECT_EQ(schema_version(db), 1);
  EXPECT_EQ(objects(db, "table"), (std::set<std::string>{"a"}));
  EXPECT_FALSE(db.in_transaction());
}

TEST_P(Migrations, RefusesGapsAndNewerDatabases) {
  auto db_ptr = open_database(private_url());
  Database& db = *db_ptr;
  const Migration gap[] = {{1, "001_a.sql", "CREATE TABLE a (x INTEGER);"},
                           {3, "003_c.sql", "CREATE TABLE c (x INTEGER);"}};
  EXPECT_THROW(migrate(db, gap), StorageError);
  EXPECT_EQ(schema_version(db), 0);

  db.set_schema_version(99);
  EXPECT_THROW(migrate(db), StorageError);
  EXPECT_EQ(schema_version(db), 99);
}

}  // namespace
}  // namespace shakelab::storage

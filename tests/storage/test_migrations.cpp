// Migrations: an empty database is upgraded step by step, re-opening applies nothing, a failing
// migration rolls back to the last good version, and bad migration lists are refused.

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage/migrations.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

std::set<std::string> objects(Database& db, const std::string& type) {
  auto lock = db.lock();
  auto s = db.prepare("SELECT name FROM sqlite_schema WHERE type = ? AND name NOT LIKE 'sqlite_%'");
  s.bind(1, type);
  std::set<std::string> out;
  while (s.step()) out.insert(s.column_text(0));
  return out;
}

TEST(Migrations, EmbeddedAreNumberedWithoutGaps) {
  const auto migrations = embedded_migrations();
  ASSERT_GE(migrations.size(), 2u);
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    EXPECT_EQ(migrations[i].version, static_cast<int>(i) + 1) << migrations[i].name;
    EXPECT_FALSE(migrations[i].sql.empty());
  }
  EXPECT_EQ(latest_schema_version(), static_cast<int>(migrations.size()));
  EXPECT_EQ(migrations[0].name, "001_init.sql");
}

TEST(Migrations, UpgradesEmptyDatabaseStepByStep) {
  Database db(":memory:");
  EXPECT_EQ(schema_version(db), 0);
  EXPECT_TRUE(objects(db, "table").empty());

  EXPECT_EQ(migrate(db, embedded_migrations(), 1), 1);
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

  EXPECT_EQ(migrate(db, embedded_migrations(), 2), 1);
  EXPECT_EQ(schema_version(db), 2);
  EXPECT_EQ(objects(db, "index").count("runs_by_spec"), 1u);

  // To the latest, then nothing left to do.
  migrate(db);
  EXPECT_EQ(schema_version(db), latest_schema_version());
  EXPECT_EQ(migrate(db), 0);
}

TEST(Migrations, ReopeningIsIdempotentAndKeepsData) {
  testing::TempDir dir;
  const auto path = dir.file("shakelab.db");
  std::int64_t spec_id = 0;
  {
    Archive archive(path);
    EXPECT_EQ(schema_version(archive.database()), latest_schema_version());
    spec_id = archive.specs().insert(testing::sample_spec());
  }
  {
    Archive archive(path);  // migrates again: must apply nothing and lose nothing
    EXPECT_EQ(migrate(archive.database()), 0);
    EXPECT_EQ(schema_version(archive.database()), latest_schema_version());
    ASSERT_TRUE(archive.specs().get(spec_id).has_value());
    EXPECT_EQ(archive.specs().count(), 1);
  }
}

TEST(Migrations, FailingMigrationRollsBackToLastGoodVersion) {
  const Migration migrations[] = {
      {1, "001_a.sql", "CREATE TABLE a (x INTEGER);"},
      // The first statement succeeds, the second fails: neither may remain.
      {2, "002_b.sql", "CREATE TABLE b (x INTEGER); INSERT INTO missing_table VALUES (1);"},
  };
  Database db(":memory:");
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

TEST(Migrations, RefusesGapsAndNewerDatabases) {
  Database db(":memory:");
  const Migration gap[] = {{1, "001_a.sql", "CREATE TABLE a (x);"},
                           {3, "003_c.sql", "CREATE TABLE c (x);"}};
  EXPECT_THROW(migrate(db, gap), StorageError);
  EXPECT_EQ(schema_version(db), 0);

  db.exec("PRAGMA user_version = 99");
  EXPECT_THROW(migrate(db), StorageError);
  EXPECT_EQ(schema_version(db), 99);
}

}  // namespace
}  // namespace shakelab::storage

// The RAII layer: connection settings, checked errors carrying SQLite's message, transactions
// that roll back on destruction, savepoints for nesting, statement cache re-entrancy.

#include <gtest/gtest.h>

#include <sqlite3.h>

#include <stdexcept>
#include <string>

#include "storage/database.hpp"
#include "storage/errors.hpp"
#include "storage/sqlite_database.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

std::int64_t count_rows(Database& db) {
  auto lock = db.lock();
  auto s = db.prepare("SELECT count(*) FROM t");
  s.step();
  return s.column_int64(0);
}

void insert(Database& db, int x) {
  auto lock = db.lock();
  auto s = db.prepare("INSERT INTO t (x) VALUES (?)");
  s.bind(1, x).run();
}

class DatabaseTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    db_ = open_database(private_url());
    db().exec("CREATE TABLE t (x INTEGER UNIQUE NOT NULL)");
  }
  Database& db() { return *db_; }
  std::unique_ptr<Database> db_;
};
SHAKELAB_BOTH_BACKENDS(DatabaseTest);

TEST(DatabaseSettings, FileDatabaseUsesWalFullSyncForeignKeysAndBusyTimeout) {
  testing::TempDir dir;
  SqliteDatabase db(dir.file("settings.db"));
  EXPECT_EQ(db.pragma("journal_mode"), "wal");
  EXPECT_EQ(db.pragma("foreign_keys"), "1");
  EXPECT_EQ(db.pragma("synchronous"), "2");  // FULL
  EXPECT_EQ(db.pragma("busy_timeout"), std::to_string(SqliteDatabase::kBusyTimeoutMs));
}

TEST(DatabaseSettings, UnopenableFileThrowsWithPath) {
  try {
    SqliteDatabase db("/nonexistent-dir-shakelab/x.db");
    FAIL() << "expected StorageError";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-shakelab/x.db"), std::string::npos);
    EXPECT_EQ(e.sqlite_code() & 0xff, SQLITE_CANTOPEN);
  }
}

TEST_P(DatabaseTest, ErrorsCarryTheBackendsMessageAndCode) {
  try {
    auto lock = db().lock();
    db().prepare("SELECT nope FROM t").step();  // PostgreSQL reports at execution
    FAIL() << "expected StorageError";
  } catch (const StorageError& e) {
    if (postgres()) {
      EXPECT_NE(std::string(e.what()).find("column \"nope\" does not exist"), std::string::npos)
          << e.what();
      EXPECT_EQ(e.sqlstate(), "42703");  // undefined_column
    } else {
      EXPECT_NE(std::string(e.what()).find("no such column: nope"), std::string::npos) << e.what();
      EXPECT_EQ(e.sqlite_code(), SQLITE_ERROR);
    }
  }
  insert(db(), 1);
  try {
    insert(db(), 1);
    FAIL() << "expected ConstraintError";
  } catch (const ConstraintError& e) {
    EXPECT_EQ(e.kind(), ConstraintError::Kind::kUnique);
    if (postgres()) {
      EXPECT_EQ(e.sqlstate(), "23505");
    } else {
      EXPECT_EQ(e.sqlite_code(), SQLITE_CONSTRAINT_UNIQUE);
    }
  }
}

TEST_P(DatabaseTest, ValuesRoundTripExactlyThroughParameters) {
  db().exec(std::string("CREATE TABLE v (i BIGINT, r DOUBLE PRECISION, s TEXT, b ") +
            (postgres() ? "BYTEA)" : "BLOB)"));
  const std::int64_t big = -9007199254740993;  // not representable as a double
  const double tiny = 4.9406564584124654e-324;
  const std::string text = "m/s\u00b2 'quoted' ? ?1";  // a '?' inside a value is no parameter
  const std::vector<std::byte> blob{std::byte{0}, std::byte{0xff}, std::byte{0x27}};
  auto lock = db().lock();
  db().prepare("INSERT INTO v (i, r, s, b) VALUES (?, ?, ?, ?)")
      .bind(1, big)
      .bind(2, tiny)
      .bind(3, text)
      .bind_blob(4, blob)
      .run();
  db().prepare("INSERT INTO v (i, r, s, b) VALUES (?, ?, ?, ?)")
      .bind(1, std::optional<std::int64_t>{})
      .bind(2, std::optional<double>{})
      .bind(3, std::optional<std::string>{})
      .bind_blob(4, {})
      .run();
  auto s = db().prepare("SELECT i, r, s, b, '?' FROM v ORDER BY i IS NULL");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_int64(0), big);
  EXPECT_EQ(s.column_double(1), tiny);
  EXPECT_EQ(s.column_text(2), text);
  const auto back = s.column_blob(3);
  EXPECT_EQ(std::vector<std::byte>(back.begin(), back.end()), blob);
  EXPECT_EQ(s.column_text(4), "?");
  ASSERT_TRUE(s.step());
  EXPECT_TRUE(s.column_is_null(0));
  EXPECT_TRUE(s.column_is_null(1));
  EXPECT_TRUE(s.column_is_null(2));
  EXPECT_FALSE(s.column_is_null(3));  // an empty BLOB is not NULL
  EXPECT_TRUE(s.column_blob(3).empty());
  EXPECT_FALSE(s.step());
}

TEST_P(DatabaseTest, TransactionRollsBackWhenNotCommitted) {
  try {
    Transaction t(db());
    insert(db(), 1);
    insert(db(), 2);
    throw std::runtime_error("simulated failure");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(count_rows(db()), 0);
  EXPECT_FALSE(db().in_transaction());

  {
    Transaction t(db());
    insert(db(), 3);
    t.commit();
  }
  EXPECT_EQ(count_rows(db()), 1);
}

TEST_P(DatabaseTest, NestedTransactionIsASavepoint) {
  Transaction outer(db());
  insert(db(), 1);
  {
    Transaction inner(db());
    insert(db(), 2);
  }  // inner rolled back only
  EXPECT_EQ(count_rows(db()), 1);
  {
    Transaction inner(db());
    insert(db(), 3);
    inner.commit();
  }
  outer.commit();
  EXPECT_EQ(count_rows(db()), 2);
  EXPECT_FALSE(db().in_transaction());
}

TEST_P(DatabaseTest, SameStatementUsedReentrantly) {
  insert(db(), 1);
  insert(db(), 2);
  auto lock = db().lock();
  const char* sql = "SELECT x FROM t ORDER BY x";
  auto outer = db().prepare(sql);
  int pairs = 0;
  while (outer.step()) {
    auto inner = db().prepare(sql);  // the cached one is busy: a private copy
    while (inner.step()) ++pairs;
  }
  EXPECT_EQ(pairs, 4);
  // And after both are released the cached statement starts from the first row again.
  auto again = db().prepare(sql);
  ASSERT_TRUE(again.step());
  EXPECT_EQ(again.column_int64(0), 1);
}

}  // namespace
}  // namespace shakelab::storage

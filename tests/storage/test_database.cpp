// The RAII layer: connection settings, checked errors carrying SQLite's message, transactions
// that roll back on destruction, savepoints for nesting, statement cache re-entrancy.

#include <gtest/gtest.h>

#include <sqlite3.h>

#include <stdexcept>
#include <string>

#include "storage/database.hpp"
#include "storage/errors.hpp"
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

class DatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override { db_.exec("CREATE TABLE t (x INTEGER UNIQUE NOT NULL)"); }
  Database db_{":memory:"};
};

TEST(DatabaseSettings, FileDatabaseUsesWalFullSyncForeignKeysAndBusyTimeout) {
  testing::TempDir dir;
  Database db(dir.file("settings.db"));
  EXPECT_EQ(db.pragma("journal_mode"), "wal");
  EXPECT_EQ(db.pragma("foreign_keys"), "1");
  EXPECT_EQ(db.pragma("synchronous"), "2");  // FULL
  EXPECT_EQ(db.pragma("busy_timeout"), std::to_string(Database::kBusyTimeoutMs));
}

TEST(DatabaseSettings, UnopenableFileThrowsWithPath) {
  try {
    Database db("/nonexistent-dir-shakelab/x.db");
    FAIL() << "expected StorageError";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-shakelab/x.db"), std::string::npos);
    EXPECT_EQ(e.sqlite_code() & 0xff, SQLITE_CANTOPEN);
  }
}

TEST_F(DatabaseTest, ErrorsCarrySqliteMessageAndCode) {
  try {
    auto lock = db_.lock();
    db_.prepare("SELECT nope FROM t");
    FAIL() << "expected StorageError";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("no such column: nope"), std::string::npos) << e.what();
    EXPECT_EQ(e.sqlite_code(), SQLITE_ERROR);
  }
  insert(db_, 1);
  try {
    insert(db_, 1);
    FAIL() << "expected ConstraintError";
  } catch (const ConstraintError& e) {
    EXPECT_EQ(e.sqlite_code(), SQLITE_CONSTRAINT_UNIQUE);
    EXPECT_NE(std::string(e.what()).find("UNIQUE"), std::string::npos) << e.what();
  }
}

TEST_F(DatabaseTest, TransactionRollsBackWhenNotCommitted) {
  try {
    Transaction t(db_);
    insert(db_, 1);
    insert(db_, 2);
    throw std::runtime_error("simulated failure");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(count_rows(db_), 0);
  EXPECT_FALSE(db_.in_transaction());

  {
    Transaction t(db_);
    insert(db_, 3);
    t.commit();
  }
  EXPECT_EQ(count_rows(db_), 1);
}

TEST_F(DatabaseTest, NestedTransactionIsASavepoint) {
  Transaction outer(db_);
  insert(db_, 1);
  {
    Transaction inner(db_);
    insert(db_, 2);
  }  // inner rolled back only
  EXPECT_EQ(count_rows(db_), 1);
  {
    Transaction inner(db_);
    insert(db_, 3);
    inner.commit();
  }
  outer.commit();
  EXPECT_EQ(count_rows(db_), 2);
  EXPECT_FALSE(db_.in_transaction());
}

TEST_F(DatabaseTest, SameStatementUsedReentrantly) {
  insert(db_, 1);
  insert(db_, 2);
  auto lock = db_.lock();
  const char* sql = "SELECT x FROM t ORDER BY x";
  auto outer = db_.prepare(sql);
  int pairs = 0;
  while (outer.step()) {
    auto inner = db_.prepare(sql);  // the cached one is busy: a private copy
    while (inner.step()) ++pairs;
  }
  EXPECT_EQ(pairs, 4);
  // And after both are released the cached statement starts from the first row again.
  auto again = db_.prepare(sql);
  ASSERT_TRUE(again.step());
  EXPECT_EQ(again.column_int64(0), 1);
}

}  // namespace
}  // namespace shakelab::storage

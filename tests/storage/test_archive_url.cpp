// Archive locations: SQLite by URL or path, PostgreSQL by libpq URI; a password in the URL is
// refused (it would land in shell history and process lists), and so is an unknown scheme.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "storage/database.hpp"
#include "storage/errors.hpp"
#include "storage/postgres_database.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

std::string refusal(const std::string& url) {
  try {
    open_database(url);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ArchiveUrl, OpensSqliteByUrlOrPath) {
  testing::TempDir dir;
  const auto path = dir.file("a.db");
  EXPECT_EQ(open_database("sqlite://" + path)->dialect(), Dialect::kSqlite);
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(open_database(dir.file("b.db"))->location(), dir.file("b.db"));
  EXPECT_EQ(open_database(":memory:")->dialect(), Dialect::kSqlite);
}

TEST(ArchiveUrl, RefusesPasswordsAndUnknownSchemes) {
  const auto with_password = refusal("postgresql://lab:s3cret@db.example:5432/shakelab");
  EXPECT_NE(with_password.find("password file"), std::string::npos) << with_password;
  EXPECT_EQ(with_password.find("s3cret"), std::string::npos) << with_password;
  EXPECT_FALSE(refusal("postgres://lab@h/db?sslmode=require&password=x").empty());
  EXPECT_FALSE(refusal("mysql://lab@h/db").empty());
  EXPECT_FALSE(refusal("sqlite://").empty());
  EXPECT_FALSE(refusal("").empty());
}

TEST(ArchiveUrl, UnreachableServerIsAStorageErrorNamingIt) {
  try {
    // Port 1 on loopback: nothing listens there; the refusal is immediate.
    open_database("postgresql://lab@127.0.0.1:1/shakelab?connect_timeout=2");
    FAIL() << "expected StorageError";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:1"), std::string::npos) << e.what();
  }
}

TEST(ArchiveUrl, ParametersTranslateOutsideQuotesOnly) {
  EXPECT_EQ(PostgresDatabase::translate_parameters("SELECT ?, ?, '?', \"a?\" WHERE x = ?"),
            "SELECT $1, $2, '?', \"a?\" WHERE x = $3");
  EXPECT_EQ(PostgresDatabase::translate_parameters("(?1 IS NULL OR a = ?1) LIMIT ?2 OFFSET ?3"),
            "($1 IS NULL OR a = $1) LIMIT $2 OFFSET $3");
  EXPECT_EQ(PostgresDatabase::translate_parameters("'it''s ?' || ?"), "'it''s ?' || $1");
}

}  // namespace
}  // namespace shakelab::storage

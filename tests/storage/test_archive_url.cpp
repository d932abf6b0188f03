// Archive locations: SQLite by URL or path, PostgreSQL by libpq URI; a password in the URL is
// refused (it would land in shell history and process lists), wherever libpq would read one,
// and so is an unknown scheme; no refusal repeats a password. The listings' table selector.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "storage/archive_url.hpp"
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

TEST(ArchiveUrl, PasswordsAreFoundAsLibpqWouldReadThem) {
  // libpq reads the user info up to '@' past a '?', and percent-decodes parameter names: a
  // password hidden either way is still refused, and no message repeats it.
  for (const std::string url : {"postgresql://lab:hunter2?x@db.example/shakelab",
                                "postgresql://lab@db.example/shakelab?pass%77ord=hunter2",
                                "postgres://lab@db.example/shakelab?password="}) {
    const auto message = refusal(url);
    EXPECT_NE(message.find("password"), std::string::npos) << url << ": " << message;
    EXPECT_EQ(message.find("hunter2"), std::string::npos) << url << ": " << message;
  }
  // An empty password after ':' is none at all (libpq sets no password).
  EXPECT_EQ(parse_archive_url("postgresql://lab:@db.example/shakelab").dialect, Dialect::kPostgres);
}

TEST(ArchiveUrl, MalformedOrForeignUrlsAreRefusedWithoutRepeatingThem) {
  // libpq's own parse error quotes the whole URL; an unknown scheme may carry a password.
  for (const std::string url : {"postgresql://lab:hunter2@[::1/shakelab",
                                "postgresql://lab@db.example/shakelab?x=%zzhunter2",
                                "mysql://lab:hunter2@db.example/shakelab"}) {
    const auto message = refusal(url);
    EXPECT_FALSE(message.empty()) << url;
    EXPECT_EQ(message.find("hunter2"), std::string::npos) << url << ": " << message;
  }
  EXPECT_NE(refusal("mysql://lab@h/db").find("'mysql'"), std::string::npos);
  EXPECT_FALSE(refusal(std::string("postgresql://lab@h/db\0:pw@", 26)).empty());
  EXPECT_FALSE(refusal(std::string("a.db\0b", 6)).empty());
}

TEST(ArchiveUrl, ParsedWithoutOpening) {
  const auto pg = parse_archive_url("postgresql://lab@127.0.0.1:1/shakelab?sslmode=require");
  EXPECT_EQ(pg.dialect, Dialect::kPostgres);
  EXPECT_EQ(pg.location, "postgresql://lab@127.0.0.1:1/shakelab?sslmode=require");
  const auto lite = parse_archive_url("sqlite:///var/lib/shakelab/a.db");
  EXPECT_EQ(lite.dialect, Dialect::kSqlite);
  EXPECT_EQ(lite.location, "/var/lib/shakelab/a.db");
  EXPECT_EQ(parse_archive_url("rel/a.db").location, "rel/a.db");
}

TEST(TableSelector, OwnAllOrOneValidName) {
  EXPECT_EQ(parse_table_selector(""), "");
  EXPECT_EQ(parse_table_selector("*"), "*");
  EXPECT_EQ(parse_table_selector("east-2.b_x"), "east-2.b_x");
  const std::string bad_ones[] = {
      "**", "a b", "no/slash", std::string(65, 'a'), "caf\xc3\xa9", std::string("a\0b", 3)};
  for (const auto& bad : bad_ones) {
    EXPECT_THROW(parse_table_selector(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace shakelab::storage

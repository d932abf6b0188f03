#include "storage/database.hpp"

#include <atomic>
#include <stdexcept>
#include <string>

#include "storage/errors.hpp"
#include "storage/postgres_database.hpp"
#include "storage/sqlite_database.hpp"

namespace shakelab::storage {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// A password in the URL would end up in shell history, `ps` and logs: refuse it outright.
void refuse_password(std::string_view url) {
  const auto authority_start = url.find("//") + 2;
  const auto authority_end = url.find_first_of("/?", authority_start);
  const auto authority = url.substr(authority_start, authority_end - authority_start);
  const auto at = authority.rfind('@');
  if (at != std::string_view::npos && authority.substr(0, at).find(':') != std::string_view::npos) {
    throw std::invalid_argument(
        "archive URL must not contain a password: put it in a password file (PGPASSFILE, "
        "~/.pgpass, or ?passfile=PATH)");
  }
  const auto query = url.find('?');
  if (query != std::string_view::npos) {
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "&" + std::string here.
    std::string params = "&";
    params.append(url.substr(query + 1));
    if (params.find("&password=") != std::string::npos) {
      throw std::invalid_argument(
          "archive URL must not contain a password parameter: use a password file (PGPASSFILE, "
          "~/.pgpass, or ?passfile=PATH)");
    }
  }
}

}  // namespace

std::unique_ptr<Database> open_database(const std::string& url) {
  if (starts_with(url, "postgresql://") || starts_with(url, "postgres://")) {
    refuse_password(url);
    return std::make_unique<PostgresDatabase>(url);
  }
  if (starts_with(url, "sqlite://")) {
    const std::string path = url.substr(std::string_view("sqlite://").size());
    if (path.empty()) throw std::invalid_argument("archive URL '" + url + "' names no file");
    return std::make_unique<SqliteDatabase>(path);
  }
  if (url.find("://") != std::string::npos) {
    throw std::invalid_argument("archive URL '" + url +
                                "': unknown scheme (expected sqlite:///PATH or "
                                "postgresql://USER@HOST:PORT/DB)");
  }
  if (url.empty()) throw std::invalid_argument("archive location is empty");
  return std::make_unique<SqliteDatabase>(url);
}

Transaction::Transaction(Database& db, Mode mode) : db_(db), lock_(db.lock()) {
  if (db_.in_transaction()) {
    static std::atomic<unsigned long> counter{0};
    savepoint_ = "shakelab_sp_" + std::to_string(counter.fetch_add(1));
    db_.exec("SAVEPOINT " + savepoint_);
  } else {
    db_.begin(mode == Mode::kSnapshot);
  }
}

Transaction::~Transaction() {
  if (done_) return;
  try {
    if (savepoint_.empty()) {
      // After some errors (e.g. SQLITE_FULL) SQLite has already rolled back by itself.
      if (db_.in_transaction()) db_.exec("ROLLBACK");
    } else {
      db_.exec("ROLLBACK TO " + savepoint_);
      db_.exec("RELEASE " + savepoint_);
    }
  } catch (...) {
    // A destructor must not throw; the connection stays usable, the server rolls back on close.
  }
}

void Transaction::commit() {
  db_.exec(savepoint_.empty() ? "COMMIT" : "RELEASE " + savepoint_);
  done_ = true;
}

}  // namespace shakelab::storage

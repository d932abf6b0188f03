#include "storage/database.hpp"

#include <atomic>
#include <stdexcept>
#include <string>

#include "storage/archive_url.hpp"
#include "storage/errors.hpp"
#include "storage/postgres_database.hpp"
#include "storage/sqlite_database.hpp"

namespace shakelab::storage {

std::unique_ptr<Database> open_database(const std::string& url) {
  auto where = parse_archive_url(url);
  if (where.dialect == Dialect::kPostgres) {
    return std::make_unique<PostgresDatabase>(where.location);
  }
  return std::make_unique<SqliteDatabase>(where.location);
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

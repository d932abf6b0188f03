#include "storage/sqlite_database.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

std::string message_of(sqlite3* db, int rc, std::string_view what) {
  std::string msg(what);
  msg += ": ";
  // sqlite3_errmsg describes the most recent failure on the connection; errstr the code.
  msg += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  msg += " (sqlite code " + std::to_string(rc) + ")";
  return msg;
}

ConstraintError::Kind constraint_kind(int rc) {
  switch (rc) {
    case SQLITE_CONSTRAINT_UNIQUE:
    case SQLITE_CONSTRAINT_PRIMARYKEY:
      return ConstraintError::Kind::kUnique;
    // An ON DELETE RESTRICT action fails with SQLITE_CONSTRAINT_TRIGGER (SQLite implements FK
    // actions as triggers); a plain FK check with SQLITE_CONSTRAINT_FOREIGNKEY.
    case SQLITE_CONSTRAINT_FOREIGNKEY:
    case SQLITE_CONSTRAINT_TRIGGER:
      return ConstraintError::Kind::kForeignKey;
    case SQLITE_CONSTRAINT_CHECK:
      return ConstraintError::Kind::kCheck;
    case SQLITE_CONSTRAINT_NOTNULL:
      return ConstraintError::Kind::kNotNull;
    default:
      return ConstraintError::Kind::kOther;
  }
}

[[noreturn]] void throw_msg(const std::string& msg, int rc) {
  if ((rc & 0xff) == SQLITE_CONSTRAINT) throw ConstraintError(msg, constraint_kind(rc), rc);
  throw StorageError(msg, rc);
}

[[noreturn]] void throw_for(sqlite3* db, int rc, std::string_view what) {
  throw_msg(message_of(db, rc, what), rc);
}

}  // namespace

// A prepared sqlite3_stmt. Cached ones go back to the cache on release(); private copies (the
// cached one was busy) are finalized.
class SqliteDatabase::Stmt final : public StatementImpl {
 public:
  Stmt(sqlite3* db, sqlite3_stmt* stmt, bool cached) : db_(db), stmt_(stmt), cached_(cached) {}
  ~Stmt() override { sqlite3_finalize(stmt_); }

  void bind_int64(int index, std::int64_t value) override {
    check_bind(sqlite3_bind_int64(stmt_, index, value), index);
  }
  void bind_double(int index, double value) override {
    check_bind(sqlite3_bind_double(stmt_, index, value), index);
  }
  void bind_text(int index, std::string_view text) override {
    // An empty string_view may have a null data(): SQLite would bind NULL instead of ''.
    const char* data = text.data() != nullptr ? text.data() : "";
    check_bind(sqlite3_bind_text64(stmt_, index, data, text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
               index);
  }
  void bind_blob(int index, std::span<const std::byte> bytes) override {
    // A zero-length BLOB must still be a BLOB, not NULL: sqlite binds NULL for a null pointer.
    static const std::byte kEmpty{};
    const void* data = bytes.empty() ? &kEmpty : bytes.data();
    check_bind(sqlite3_bind_blob64(stmt_, index, data, bytes.size(), SQLITE_TRANSIENT), index);
  }
  void bind_null(int index, NullType) override {
    check_bind(sqlite3_bind_null(stmt_, index), index);
  }
  bool step() override {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw_for(db_, rc, "executing \"" + std::string(sqlite3_sql(stmt_)) + "\"");
  }
  std::int64_t column_int64(int col) const override { return sqlite3_column_int64(stmt_, col); }
  double column_double(int col) const override { return sqlite3_column_double(stmt_, col); }
  std::string column_text(int col) const override {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    const int size = sqlite3_column_bytes(stmt_, col);
    return text == nullptr ? std::string() : std::string(text, static_cast<std::size_t>(size));
  }
  bool column_is_null(int col) const override {
    return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
  }
  std::span<const std::byte> column_blob(int col) const override {
    const void* data = sqlite3_column_blob(stmt_, col);
    const int size = sqlite3_column_bytes(stmt_, col);
    if (data == nullptr || size <= 0) return {};
    return {static_cast<const std::byte*>(data), static_cast<std::size_t>(size)};
  }
  void release() noexcept override {
    if (!cached_) {
      delete this;
      return;
    }
    // reset's return code repeats the last step's error, already reported by step().
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    in_use = false;
  }

  bool in_use = false;

 private:
  void check_bind(int rc, int index) {
    if (rc != SQLITE_OK) {
      throw_for(db_, rc,
                "binding parameter " + std::to_string(index) + " of \"" +
                    std::string(sqlite3_sql(stmt_)) + "\"");
    }
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  bool cached_;
};

SqliteDatabase::SqliteDatabase(const std::string& path) : Database(path) {
  // NOMUTEX: the connection is serialised by our mutex, SQLite's own would be redundant.
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = message_of(db_, rc, "opening database '" + path + "'");
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw StorageError(msg, rc);
  }
  try {
    check(sqlite3_extended_result_codes(db_, 1), "enabling extended result codes");
    check(sqlite3_busy_timeout(db_, kBusyTimeoutMs), "setting busy timeout");
    exec("PRAGMA foreign_keys = ON");
    if (pragma("foreign_keys") != "1") {
      throw StorageError("database '" + path + "': foreign keys could not be enabled");
    }
    // An in-memory database has no WAL (it reports "memory"); a file must accept WAL.
    const std::string mode = [&] {
      auto stmt = prepare("PRAGMA journal_mode = WAL");
      return stmt.step() ? stmt.column_text(0) : std::string();
    }();
    if (mode != "wal" && mode != "memory") {
      throw StorageError("database '" + path + "': journal_mode WAL refused (got '" + mode + "')");
    }
    exec("PRAGMA synchronous = FULL");
  } catch (...) {
    for (auto& [sql, stmt] : cache_) delete stmt;
    cache_.clear();
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw;
  }
}

SqliteDatabase::~SqliteDatabase() {
  for (int fd : claim_fds_) close(fd);  // releases the flocks
  for (auto& [sql, stmt] : cache_) delete stmt;
  // close_v2 defers the close if something is still open, instead of failing.
  sqlite3_close_v2(db_);
}

void SqliteDatabase::check(int rc, std::string_view what) const {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE) return;
  throw_for(db_, rc, what);
}

Statement SqliteDatabase::prepare(std::string_view sql) {
  auto [it, inserted] = cache_.try_emplace(std::string(sql), nullptr);
  if (inserted) {
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
    if (rc != SQLITE_OK) {
      cache_.erase(it);
      throw_for(db_, rc, "preparing \"" + std::string(sql) + "\"");
    }
    it->second = new Stmt(db_, stmt, true);
  }
  Stmt* cached = it->second;
  if (!cached->in_use) {
    cached->in_use = true;
    return Statement(cached);
  }
  // Re-entrant use of the same SQL (e.g. a nested call while iterating): a private copy.
  sqlite3_stmt* stmt = nullptr;
  check(sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr),
        "preparing \"" + std::string(sql) + "\"");
  return Statement(new Stmt(db_, stmt, false));
}

void SqliteDatabase::exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = "executing script: ";
    msg += err != nullptr ? err : sqlite3_errstr(rc);
    msg += " (sqlite code " + std::to_string(rc) + ")";
    sqlite3_free(err);
    throw_msg(msg, rc);
  }
}

std::string SqliteDatabase::pragma(std::string_view name) {
  auto lock_guard = lock();
  auto stmt = prepare("PRAGMA " + std::string(name));
  return stmt.step() ? stmt.column_text(0) : std::string();
}

int SqliteDatabase::changes() const { return sqlite3_changes(db_); }

bool SqliteDatabase::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

void SqliteDatabase::begin(bool snapshot) {
  // IMMEDIATE takes the write lock up front, so a write transaction cannot fail half-way with
  // SQLITE_BUSY on lock upgrade. A deferred one reads a consistent WAL snapshot.
  exec(snapshot ? "BEGIN DEFERRED" : "BEGIN IMMEDIATE");
}

bool SqliteDatabase::try_claim(std::string_view key) {
  if (location() == ":memory:" || location().empty()) return true;
  const std::string file = location() + ".claim-" + std::string(key);
  const int fd = open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw StorageError("cannot open claim file '" + file + "'");
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    return false;
  }
  claim_fds_.push_back(fd);
  return true;
}

int SqliteDatabase::schema_version() { return std::stoi(pragma("user_version")); }

void SqliteDatabase::set_schema_version(int version) {
  // user_version lives in the database header, written inside the caller's transaction.
  exec("PRAGMA user_version = " + std::to_string(version));
}

std::int64_t SqliteDatabase::size_bytes() {
  return std::stoll(pragma("page_count")) * std::stoll(pragma("page_size"));
}

std::string SqliteDatabase::integrity_check() {
  auto lock_guard = lock();
  std::string out;
  {
    auto s = prepare("PRAGMA integrity_check");
    while (s.step()) {
      if (!out.empty()) out += "\n";
      out += s.column_text(0);
    }
  }
  // integrity_check does not look at foreign keys; a row written while they were off would
  // reference nothing.
  auto s = prepare("PRAGMA foreign_key_check");
  while (s.step()) {
    if (out == "ok") out.clear();
    if (!out.empty()) out += "\n";
    out += "row " + s.column_text(1) + " of " + s.column_text(0) + " references a missing row of " +
           s.column_text(2);
  }
  return out;
}

}  // namespace shakelab::storage

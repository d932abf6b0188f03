#include "storage/database.hpp"

#include <sqlite3.h>

#include <atomic>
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

[[noreturn]] void throw_for(sqlite3* db, int rc, std::string_view what) {
  const std::string msg = message_of(db, rc, what);
  if ((rc & 0xff) == SQLITE_CONSTRAINT) throw ConstraintError(msg, rc);
  throw StorageError(msg, rc);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(other.stmt_), in_use_(other.in_use_) {
  other.stmt_ = nullptr;
}

Statement::~Statement() {
  if (stmt_ != nullptr) Database::release(stmt_, in_use_);
}

void Statement::check_bind(int rc, int index) {
  if (rc != SQLITE_OK) {
    throw_for(db_->db_, rc,
              "binding parameter " + std::to_string(index) + " of \"" +
                  std::string(sqlite3_sql(stmt_)) + "\"");
  }
}

Statement& Statement::bind(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  check_bind(sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind(int index, std::string_view text) {
  // An empty string_view may have a null data(): SQLite would bind NULL instead of ''.
  const char* data = text.data() != nullptr ? text.data() : "";
  check_bind(sqlite3_bind_text64(stmt_, index, data, text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
             index);
  return *this;
}

Statement& Statement::bind(int index, const std::optional<std::string>& text) {
  return text ? bind(index, std::string_view(*text)) : bind_null(index);
}

Statement& Statement::bind(int index, const std::optional<double>& value) {
  return value ? bind(index, *value) : bind_null(index);
}

Statement& Statement::bind(int index, const std::optional<std::int64_t>& value) {
  return value ? bind(index, *value) : bind_null(index);
}

Statement& Statement::bind_null(int index) {
  check_bind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

Statement& Statement::bind_blob(int index, std::span<const std::byte> bytes) {
  // A zero-length BLOB must still be a BLOB, not NULL: sqlite binds NULL for a null pointer.
  static const std::byte kEmpty{};
  const void* data = bytes.empty() ? &kEmpty : bytes.data();
  check_bind(sqlite3_bind_blob64(stmt_, index, data, bytes.size(), SQLITE_TRANSIENT), index);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw_for(db_->db_, rc, "executing \"" + std::string(sqlite3_sql(stmt_)) + "\"");
}

void Statement::run() {
  while (step()) {
  }
}

std::int64_t Statement::column_int64(int col) const { return sqlite3_column_int64(stmt_, col); }

double Statement::column_double(int col) const { return sqlite3_column_double(stmt_, col); }

std::string Statement::column_text(int col) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  const int size = sqlite3_column_bytes(stmt_, col);
  return text == nullptr ? std::string() : std::string(text, static_cast<std::size_t>(size));
}

std::optional<std::string> Statement::column_optional_text(int col) const {
  if (column_is_null(col)) return std::nullopt;
  return column_text(col);
}

std::optional<double> Statement::column_optional_double(int col) const {
  if (column_is_null(col)) return std::nullopt;
  return column_double(col);
}

std::optional<std::int64_t> Statement::column_optional_int64(int col) const {
  if (column_is_null(col)) return std::nullopt;
  return column_int64(col);
}

bool Statement::column_is_null(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}

std::span<const std::byte> Statement::column_blob(int col) const {
  const void* data = sqlite3_column_blob(stmt_, col);
  const int size = sqlite3_column_bytes(stmt_, col);
  if (data == nullptr || size <= 0) return {};
  return {static_cast<const std::byte*>(data), static_cast<std::size_t>(size)};
}

// ---------------------------------------------------------------------------------------------
// Database

Database::Database(const std::string& path) : path_(path) {
  // NOMUTEX: the connection is serialised by mutex_, SQLite's own mutex would be redundant.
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
    for (auto& [sql, cached] : cache_) sqlite3_finalize(cached.stmt);
    cache_.clear();
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw;
  }
}

Database::~Database() {
  for (auto& [sql, cached] : cache_) sqlite3_finalize(cached.stmt);
  // close_v2 defers the close if something is still open, instead of failing.
  sqlite3_close_v2(db_);
}

void Database::check(int rc, std::string_view what) const {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE) return;
  throw_for(db_, rc, what);
}

Statement Database::prepare(std::string_view sql) {
  auto [it, inserted] = cache_.try_emplace(std::string(sql));
  CachedStatement& cached = it->second;
  if (inserted) {
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
    if (rc != SQLITE_OK) {
      cache_.erase(it);
      throw_for(db_, rc, "preparing \"" + std::string(sql) + "\"");
    }
    cached.stmt = stmt;
  }
  if (!cached.in_use) {
    cached.in_use = true;
    return Statement(this, cached.stmt, &cached.in_use);
  }
  // Re-entrant use of the same SQL (e.g. a nested call while iterating): a private copy.
  sqlite3_stmt* stmt = nullptr;
  check(sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr),
        "preparing \"" + std::string(sql) + "\"");
  return Statement(this, stmt, nullptr);
}

void Database::release(sqlite3_stmt* stmt, bool* in_use) noexcept {
  if (in_use == nullptr) {
    sqlite3_finalize(stmt);
    return;
  }
  // reset's return code repeats the last step's error, already reported by step().
  sqlite3_reset(stmt);
  sqlite3_clear_bindings(stmt);
  *in_use = false;  // unordered_map nodes are stable, so the flag outlives this handle
}

void Database::exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = "executing script: ";
    msg += err != nullptr ? err : sqlite3_errstr(rc);
    msg += " (sqlite code " + std::to_string(rc) + ")";
    sqlite3_free(err);
    if ((rc & 0xff) == SQLITE_CONSTRAINT) throw ConstraintError(msg, rc);
    throw StorageError(msg, rc);
  }
}

std::string Database::pragma(std::string_view name) {
  auto lock_guard = lock();
  auto stmt = prepare("PRAGMA " + std::string(name));
  return stmt.step() ? stmt.column_text(0) : std::string();
}

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }

int Database::changes() const { return sqlite3_changes(db_); }

bool Database::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Database& db) : db_(db), lock_(db.lock()) {
  if (db_.in_transaction()) {
    static std::atomic<unsigned long> counter{0};
    savepoint_ = "shakelab_sp_" + std::to_string(counter.fetch_add(1));
    db_.exec("SAVEPOINT " + savepoint_);
  } else {
    db_.exec("BEGIN IMMEDIATE");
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
    // A destructor must not throw; the connection stays usable, SQLite rolls back on close.
  }
}

void Transaction::commit() {
  db_.exec(savepoint_.empty() ? "COMMIT" : "RELEASE " + savepoint_);
  done_ = true;
}

}  // namespace shakelab::storage

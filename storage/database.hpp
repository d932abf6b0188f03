#pragma once
/// @file
/// A thin RAII layer over one SQLite connection: checked return codes, cached prepared
/// statements, RAII transactions, and a mutex that serialises the connection between threads.
///
/// Thread safety: one Database is one connection guarded by a recursive mutex. Every repository
/// method takes the lock for its duration; a Transaction holds it from construction to
/// commit/rollback, so a multi-statement unit is never interleaved with another thread's
/// statements. At the archive's write rate (a few rows per job, one batch of signals per run)
/// serialising is cheaper than it is worth to reason about several connections. Not RT-safe:
/// never call from the control loop.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace shakelab::storage {

class Database;

/// A prepared statement in use. Obtained from Database::prepare(); bind parameters (1-based),
/// then step() through rows. Resets itself and clears its bindings on destruction so the
/// cached statement is ready for the next user. Not copyable.
class Statement {
 public:
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  ~Statement();

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) {
    return bind(index, std::string_view(text));
  }
  /// Binds NULL when the value is absent.
  Statement& bind(int index, const std::optional<std::string>& text);
  Statement& bind(int index, const std::optional<double>& value);
  Statement& bind(int index, const std::optional<std::int64_t>& value);
  Statement& bind_null(int index);
  Statement& bind_blob(int index, std::span<const std::byte> bytes);

  /// Advances: true when a row is available, false when done. Throws StorageError (or
  /// ConstraintError) on failure.
  bool step();
  /// Runs a statement that returns no rows (or whose rows are not wanted).
  void run();

  std::int64_t column_int64(int col) const;
  double column_double(int col) const;
  std::string column_text(int col) const;
  std::optional<std::string> column_optional_text(int col) const;
  std::optional<double> column_optional_double(int col) const;
  std::optional<std::int64_t> column_optional_int64(int col) const;
  bool column_is_null(int col) const;
  /// The BLOB bytes; valid until the next step()/reset.
  std::span<const std::byte> column_blob(int col) const;

 private:
  friend class Database;
  Statement(Database* db, sqlite3_stmt* stmt, bool* in_use) noexcept
      : db_(db), stmt_(stmt), in_use_(in_use) {}
  void check_bind(int rc, int index);

  Database* db_;
  sqlite3_stmt* stmt_;
  bool* in_use_;  // the cache entry's flag; nullptr for an uncached statement we own
};

/// One SQLite connection. Opening applies the connection settings:
/// - journal_mode=WAL: readers do not block the writer (the API reads while a run writes);
/// - foreign_keys=ON: a run cannot reference a missing spec, a spec in use cannot be deleted;
/// - busy_timeout: another process (a backup, the sqlite3 shell) holding a lock is waited for;
/// - synchronous=FULL: a lab record must survive a power loss, not only a process crash; WAL
///   with NORMAL could lose the last committed run. At our write rate (a handful of commits
///   per job) the cost of an fsync per commit is negligible.
class Database {
 public:
  /// Busy timeout applied at open.
  static constexpr int kBusyTimeoutMs = 5000;

  /// Opens (creating if missing) the database at `path`; ":memory:" for a private in-memory
  /// database. Throws StorageError if the file cannot be opened or a setting is refused.
  explicit Database(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// Takes the connection lock (recursive). Hold it across any sequence of statements that
  /// must not interleave with other threads; Transaction does so itself.
  [[nodiscard]] std::unique_lock<std::recursive_mutex> lock() const {
    return std::unique_lock<std::recursive_mutex>(mutex_);
  }

  /// A prepared statement for `sql`, from the cache (prepared once per connection). If the
  /// cached one is still in use by an enclosing caller, a fresh statement is prepared. The
  /// caller must hold lock() for as long as the Statement lives.
  Statement prepare(std::string_view sql);

  /// Executes one or more statements without results (migration scripts, PRAGMAs).
  void exec(std::string_view sql);

  /// `PRAGMA name` read back as text (first column of the first row), e.g. "wal".
  std::string pragma(std::string_view name);

  /// Rowid of the last successful INSERT on this connection.
  std::int64_t last_insert_rowid() const;
  /// Rows changed by the last INSERT/UPDATE/DELETE.
  int changes() const;
  /// True while a transaction is open on this connection.
  bool in_transaction() const;
  /// The path given to the constructor.
  const std::string& path() const { return path_; }

  /// Throws StorageError/ConstraintError unless rc is SQLITE_OK/ROW/DONE; `what` prefixes the
  /// message.
  void check(int rc, std::string_view what) const;

  /// Raw handle, for tests and diagnostics only.
  sqlite3* handle() const { return db_; }

 private:
  friend class Statement;
  struct CachedStatement {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  static void release(sqlite3_stmt* stmt, bool* in_use) noexcept;

  std::string path_;
  sqlite3* db_ = nullptr;
  mutable std::recursive_mutex mutex_;
  std::unordered_map<std::string, CachedStatement> cache_;
};

/// RAII transaction: `Transaction t(db); ...; t.commit();` - rolls back when destroyed without
/// commit (an exception escaped). Holds the connection lock for its lifetime. The outermost
/// transaction is BEGIN IMMEDIATE (takes the write lock up front, so it cannot fail half-way
/// with SQLITE_BUSY on lock upgrade); a nested one becomes a SAVEPOINT, so repository methods
/// that open their own transaction compose inside a caller's.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  /// Commits (or releases the savepoint). Throws StorageError on failure, in which case the
  /// destructor still rolls back.
  void commit();

 private:
  Database& db_;
  std::unique_lock<std::recursive_mutex> lock_;
  std::string savepoint_;  // empty for the outermost transaction
  bool done_ = false;
};

}  // namespace shakelab::storage

#pragma once
/// @file
/// One connection to the archive's database, SQLite or PostgreSQL, behind one interface:
/// checked errors, prepared statements with typed binding, RAII transactions, and a mutex that
/// serialises the connection between threads. The repositories speak a common subset of SQL:
/// parameters are written `?` or `?N` (translated to `$N` for PostgreSQL), inserts return their
/// id with `RETURNING id`, guarded transitions are conditional UPDATEs checked with changes().
///
/// Thread safety: one Database is one connection guarded by a recursive mutex. Every repository
/// method takes the lock for its duration; a Transaction holds it from construction to
/// commit/rollback, so a multi-statement unit is never interleaved with another thread's
/// statements. Between processes (several servers sharing a PostgreSQL archive), the database's
/// own transactions isolate writers. Not RT-safe: never call from the control loop.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace shakelab::storage {

enum class Dialect { kSqlite, kPostgres };

/// The backend side of a Statement. Implemented by each backend; users go through Statement.
class StatementImpl {
 public:
  virtual ~StatementImpl() = default;
  virtual void bind_int64(int index, std::int64_t value) = 0;
  virtual void bind_double(int index, double value) = 0;
  virtual void bind_text(int index, std::string_view text) = 0;
  virtual void bind_blob(int index, std::span<const std::byte> bytes) = 0;
  /// A NULL of the given kind (PostgreSQL needs a type for `?1 IS NULL`).
  enum class NullType { kInt64, kDouble, kText, kBlob };
  virtual void bind_null(int index, NullType type) = 0;
  virtual bool step() = 0;
  virtual std::int64_t column_int64(int col) const = 0;
  virtual double column_double(int col) const = 0;
  virtual std::string column_text(int col) const = 0;
  virtual bool column_is_null(int col) const = 0;
  virtual std::span<const std::byte> column_blob(int col) const = 0;
  /// Called when the Statement is done: reset for reuse (a cached statement) or delete this.
  virtual void release() noexcept = 0;
};

/// A prepared statement in use. Obtained from Database::prepare(); bind parameters (1-based),
/// then step() through rows. Releases itself on destruction so a cached statement is ready for
/// the next user. Not copyable.
class Statement {
 public:
  explicit Statement(StatementImpl* impl) noexcept : impl_(impl) {}
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept : impl_(other.impl_) { other.impl_ = nullptr; }
  Statement& operator=(Statement&&) = delete;
  ~Statement() {
    if (impl_ != nullptr) impl_->release();
  }

  Statement& bind(int index, std::int64_t value) {
    impl_->bind_int64(index, value);
    return *this;
  }
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value) {
    impl_->bind_double(index, value);
    return *this;
  }
  Statement& bind(int index, std::string_view text) {
    impl_->bind_text(index, text);
    return *this;
  }
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) {
    return bind(index, std::string_view(text));
  }
  /// Binds a typed NULL when the value is absent.
  Statement& bind(int index, const std::optional<std::string>& text) {
    return text ? bind(index, std::string_view(*text))
                : bind_null(index, StatementImpl::NullType::kText);
  }
  Statement& bind(int index, const std::optional<double>& value) {
    return value ? bind(index, *value) : bind_null(index, StatementImpl::NullType::kDouble);
  }
  Statement& bind(int index, const std::optional<std::int64_t>& value) {
    return value ? bind(index, *value) : bind_null(index, StatementImpl::NullType::kInt64);
  }
  Statement& bind_null(int index, StatementImpl::NullType type = StatementImpl::NullType::kText) {
    impl_->bind_null(index, type);
    return *this;
  }
  Statement& bind_blob(int index, std::span<const std::byte> bytes) {
    impl_->bind_blob(index, bytes);
    return *this;
  }

  /// Advances: true when a row is available, false when done. Throws StorageError (or
  /// ConstraintError) on failure.
  bool step() { return impl_->step(); }
  /// Runs a statement that returns no rows (or whose rows are not wanted).
  void run() {
    while (step()) {
    }
  }
  /// Runs an `INSERT ... RETURNING id` to completion and returns the id (SQLite refuses to
  /// commit while a statement is still in progress).
  std::int64_t run_returning_id() {
    if (!step()) throw std::logic_error("INSERT ... RETURNING id returned no row");
    const std::int64_t id = column_int64(0);
    run();
    return id;
  }

  std::int64_t column_int64(int col) const { return impl_->column_int64(col); }
  double column_double(int col) const { return impl_->column_double(col); }
  std::string column_text(int col) const { return impl_->column_text(col); }
  std::optional<std::string> column_optional_text(int col) const {
    if (column_is_null(col)) return std::nullopt;
    return column_text(col);
  }
  std::optional<double> column_optional_double(int col) const {
    if (column_is_null(col)) return std::nullopt;
    return column_double(col);
  }
  std::optional<std::int64_t> column_optional_int64(int col) const {
    if (column_is_null(col)) return std::nullopt;
    return column_int64(col);
  }
  bool column_is_null(int col) const { return impl_->column_is_null(col); }
  /// The BLOB bytes; valid until the next step() or the Statement's end.
  std::span<const std::byte> column_blob(int col) const { return impl_->column_blob(col); }

 private:
  StatementImpl* impl_;
};

/// One connection to the archive's database. Open with open_database().
class Database {
 public:
  virtual ~Database() = default;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  virtual Dialect dialect() const = 0;

  /// Takes the connection lock (recursive). Hold it across any sequence of statements that
  /// must not interleave with other threads; Transaction does so itself.
  [[nodiscard]] std::unique_lock<std::recursive_mutex> lock() const {
    return std::unique_lock<std::recursive_mutex>(mutex_);
  }

  /// A prepared statement for `sql`. The caller must hold lock() while the Statement lives.
  virtual Statement prepare(std::string_view sql) = 0;
  /// Executes one or more statements without parameters or results (migrations, settings).
  virtual void exec(std::string_view sql) = 0;
  /// Rows changed by the last INSERT/UPDATE/DELETE on this connection.
  virtual int changes() const = 0;
  /// True while a transaction is open on this connection.
  virtual bool in_transaction() const = 0;

  /// Starts the outermost transaction. `snapshot`: a read-only, consistent view of the whole
  /// database for its duration (PostgreSQL REPEATABLE READ; SQLite's read transaction in WAL).
  /// Otherwise a write transaction (SQLite BEGIN IMMEDIATE, PostgreSQL READ COMMITTED).
  virtual void begin(bool snapshot) = 0;
  /// Serialises writers on `key` until the end of the current transaction, across processes
  /// (PostgreSQL advisory lock; SQLite's BEGIN IMMEDIATE already serialises every writer).
  virtual void lock_key(std::string_view key) = 0;

  /// Claims `key` for the life of this connection, across processes: false when another
  /// connection holds it. PostgreSQL: a session advisory lock (freed when the process dies, so
  /// a killed server's claim ends with its connection); SQLite: flock on a file beside the
  /// database (always true for ":memory:").
  virtual bool try_claim(std::string_view key) = 0;

  /// Schema version (0 for an empty database), and its update inside a migration transaction.
  virtual int schema_version() = 0;
  virtual void set_schema_version(int version) = 0;

  /// Bytes the archive's tables occupy on disk (indexes and large values included).
  virtual std::int64_t size_bytes() = 0;
  /// The backend's consistency check: "ok" when healthy, else its findings.
  virtual std::string integrity_check() = 0;

  /// The location given at open (a password never appears in it).
  const std::string& location() const { return location_; }

 protected:
  explicit Database(std::string location) : location_(std::move(location)) {}

 private:
  std::string location_;
  mutable std::recursive_mutex mutex_;
};

/// Opens the archive database named by `url`:
/// - `sqlite:///ABSOLUTE/PATH`, `sqlite://RELATIVE/PATH`, a plain path, or ":memory:" (SQLite);
/// - `postgresql://USER@HOST:PORT/DB[?param=...]` (also `postgres://`): libpq connection URI.
///   The password comes from a password file (PGPASSFILE, ~/.pgpass or `?passfile=PATH`), never
///   from the URL: a URL with a password throws std::invalid_argument.
/// Throws StorageError when the database cannot be opened or reached.
std::unique_ptr<Database> open_database(const std::string& url);

/// RAII transaction: `Transaction t(db); ...; t.commit();` - rolls back when destroyed without
/// commit (an exception escaped). Holds the connection lock for its lifetime. A nested one
/// becomes a SAVEPOINT, so repository methods that open their own transaction compose inside a
/// caller's.
class Transaction {
 public:
  enum class Mode { kWrite, kSnapshot };
  explicit Transaction(Database& db, Mode mode = Mode::kWrite);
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

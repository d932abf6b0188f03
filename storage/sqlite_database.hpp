#pragma once
/// @file
/// The SQLite backend of Database: the embedded default, one file per server.
///
/// Settings at open:
/// - journal_mode=WAL: readers do not block the writer (the API reads while a run writes);
/// - foreign_keys=ON: a run cannot reference a missing spec, a spec in use cannot be deleted;
/// - busy_timeout: another process (a backup, the sqlite3 shell) holding a lock is waited for;
/// - synchronous=FULL: a lab record must survive a power loss, not only a process crash; WAL
///   with NORMAL could lose the last committed run. At our write rate (a handful of commits
///   per job) the cost of an fsync per commit is negligible.
/// Statements are prepared once per connection and cached. Not RT-safe.

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storage/database.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace shakelab::storage {

class SqliteDatabase final : public Database {
 public:
  /// Busy timeout applied at open.
  static constexpr int kBusyTimeoutMs = 5000;

  /// Opens (creating if missing) the database at `path`; ":memory:" for a private in-memory
  /// database. Throws StorageError if the file cannot be opened or a setting is refused.
  explicit SqliteDatabase(const std::string& path);
  ~SqliteDatabase() override;

  Dialect dialect() const override { return Dialect::kSqlite; }
  /// From the cache (prepared once per connection). If the cached one is still in use by an
  /// enclosing caller, a fresh statement is prepared.
  Statement prepare(std::string_view sql) override;
  void exec(std::string_view sql) override;
  int changes() const override;
  bool in_transaction() const override;
  void begin(bool snapshot) override;
  void lock_key(std::string_view) override {}
  /// flock(LOCK_EX | LOCK_NB) on PATH.claim-KEY.
  bool try_claim(std::string_view key) override;
  /// `PRAGMA user_version`.
  int schema_version() override;
  void set_schema_version(int version) override;
  /// page_count * page_size of the main database.
  std::int64_t size_bytes() override;
  /// `PRAGMA integrity_check` and `PRAGMA foreign_key_check`.
  std::string integrity_check() override;

  /// `PRAGMA name` read back as text (first column of the first row), e.g. "wal".
  std::string pragma(std::string_view name);
  /// Throws StorageError/ConstraintError unless rc is SQLITE_OK/ROW/DONE; `what` prefixes the
  /// message.
  void check(int rc, std::string_view what) const;
  /// Raw handle, for tests and diagnostics only.
  sqlite3* handle() const { return db_; }

 private:
  class Stmt;
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, Stmt*> cache_;
  std::vector<int> claim_fds_;
};

}  // namespace shakelab::storage

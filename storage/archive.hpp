#pragma once
/// @file
/// The archive: one database (SQLite file or PostgreSQL) migrated to the latest schema, with
/// one repository per aggregate, seen from one shake table. This is what the server owns.
///
/// A fleet: several servers, each with its own table name, may share one PostgreSQL archive.
/// Every record names its table; listings default to this archive's table; records of other
/// tables are read-only here (ForeignTable); crash recovery touches this table's jobs only.
/// Thread-safe (one mutex-serialised connection, see database.hpp); not RT-safe.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storage/audit_repository.hpp"
#include "storage/database.hpp"
#include "storage/identification_repository.hpp"
#include "storage/run_repository.hpp"
#include "storage/spec_repository.hpp"
#include "storage/time.hpp"
#include "storage/token_repository.hpp"

namespace shakelab::storage {

/// How many rows mark_interrupted_on_startup() changed.
struct RecoveryCount {
  int runs = 0;
  int identifications = 0;
  int total() const { return runs + identifications; }
};

/// Sizes for /metrics and the benchmark.
struct ArchiveStats {
  std::int64_t database_bytes = 0;       ///< on disk, indexes included (Database::size_bytes)
  std::int64_t runs = 0;                 ///< all tables
  std::int64_t signals = 0;              ///< stored signal rows, all tables
  std::int64_t signal_raw_bytes = 0;     ///< 8 bytes per stored sample
  std::int64_t signal_stored_bytes = 0;  ///< after compression
};

/// One shake table of the archive, for browsing a fleet.
struct TableSummary {
  std::string name;
  std::int64_t specs = 0;
  std::int64_t identifications = 0;
  std::int64_t runs = 0;
  std::optional<std::string> last_activity_at;  ///< newest created_at of its records (RFC 3339)
};

/// How far integrity_check() looks.
enum class IntegrityDepth {
  kQuick,  ///< the backend's check and the cross-record checks (no signal data is read)
  kFull,   ///< also decodes every stored signal and spectrum (reads the whole archive)
};

class Archive {
 public:
  /// Opens (creating if missing) the archive at `url` (open_database(): sqlite:///PATH, a path,
  /// ":memory:", postgresql://USER@HOST:PORT/DB) as table `table_name`, and applies the pending
  /// migrations. Throws StorageError; std::invalid_argument for a bad URL or table name.
  explicit Archive(const std::string& url, std::string table_name = std::string(kDefaultTableName));

  /// This archive's table.
  const std::string& table_name() const { return table_; }

  /// Claims the table name for this process, so that two servers never run as the same table
  /// on one archive (each would take the other's running jobs for interrupted). Conflict when
  /// another live server still holds it after `wait` (a server killed a moment ago holds it
  /// until PostgreSQL notices its closed connection); the claim ends with this Archive or the
  /// process.
  void claim_table(std::chrono::milliseconds wait = std::chrono::seconds(5));

  /// Crash recovery, to call once at start-up before any job is accepted: every run and
  /// identification of this table left queued or running (the previous process died) becomes
  /// interrupted, with finished_at = `at` and error = `reason`. Nothing is resumed. Other
  /// tables' jobs are not touched. One transaction.
  RecoveryCount mark_interrupted_on_startup(std::string_view reason,
                                            const std::string& at = now_rfc3339());

  /// The archive's consistency: "ok", or one line per problem found.
  /// - the backend's own check: SQLite's `PRAGMA integrity_check` (pages, indexes, constraints)
  ///   and `PRAGMA foreign_key_check`; on PostgreSQL the page-checksum failures the server
  ///   counted for this database, indexes left invalid, and amcheck's B-tree check of every
  ///   index of the archive when the amcheck extension is installed (PostgreSQL checks pages
  ///   as it reads them; there is no full scan like SQLite's);
  /// - the same cross-record checks on both: every run's spec and identification, every
  ///   signal's run, spectrum's and approval's identification exist; no signals remain of a
  ///   run whose signals were deleted; each signal's stored size is its data's; at most one
  ///   current approval per table;
  /// - kFull: every signal decodes to its sample count and every spectrum to whole values.
  std::string integrity_check(IntegrityDepth depth = IntegrityDepth::kQuick);
  /// The tables that have records in this archive, by name; this archive's table is always
  /// among them.
  std::vector<TableSummary> tables();
  ArchiveStats stats();

  Database& database() { return *db_; }
  SpecRepository& specs() { return specs_; }
  IdentificationRepository& identifications() { return identifications_; }
  RunRepository& runs() { return runs_; }
  AuditRepository& audit() { return audit_; }
  TokenRepository& tokens() { return tokens_; }

 private:
  std::string table_;
  std::unique_ptr<Database> db_;
  SpecRepository specs_;
  IdentificationRepository identifications_;
  RunRepository runs_;
  AuditRepository audit_;
  TokenRepository tokens_;
};

}  // namespace shakelab::storage

#pragma once
/// @file
/// The archive: one SQLite database migrated to the latest schema, with one repository per
/// aggregate. This is what the server owns. Thread-safe (one mutex-serialised connection, see
/// database.hpp); not RT-safe.

#include <string>
#include <string_view>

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

class Archive {
 public:
  /// Opens (creating if missing) the database at `path` (":memory:" for tests) and applies the
  /// pending migrations. Throws StorageError.
  explicit Archive(const std::string& path);

  /// Crash recovery, to call once at start-up before any job is accepted: every run and
  /// identification left queued or running (the previous process died) becomes interrupted,
  /// with finished_at = `at` and error = `reason`. Nothing is resumed. One transaction.
  RecoveryCount mark_interrupted_on_startup(std::string_view reason,
                                            const std::string& at = now_rfc3339());

  /// `PRAGMA integrity_check`: "ok" for a healthy database, else SQLite's findings.
  std::string integrity_check();

  Database& database() { return db_; }
  SpecRepository& specs() { return specs_; }
  IdentificationRepository& identifications() { return identifications_; }
  RunRepository& runs() { return runs_; }
  AuditRepository& audit() { return audit_; }
  TokenRepository& tokens() { return tokens_; }

 private:
  Database db_;
  SpecRepository specs_;
  IdentificationRepository identifications_;
  RunRepository runs_;
  AuditRepository audit_;
  TokenRepository tokens_;
};

}  // namespace shakelab::storage

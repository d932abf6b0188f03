#pragma once
/// @file
/// The audit log: who did what, when, with what outcome. Append-only. Not RT-safe.

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage {

struct AuditEntry {
  std::int64_t id = 0;  ///< assigned by append(); ignored on input
  std::string at;       ///< RFC 3339
  std::string actor;    ///< token name, or "anonymous"
  std::string role;     ///< viewer | operator | engineer | "" (unauthenticated)
  std::string action;   ///< e.g. "POST /api/v1/runs"
  std::string target;   ///< e.g. "runs/12"
  int outcome = 0;      ///< HTTP status code returned
  std::string detail;
};

/// What an unauthenticated, refused call may write. Anyone who reaches the port can make such
/// calls, so they must not be able to grow the archive without limit: each row is cut short
/// and rows are rate-limited (a token bucket); the rows left out are counted and the next row
/// written says how many.
struct AuditBounds {
  std::size_t max_text_bytes = 256;  ///< action, target and detail cut to this (UTF-8 safe)
  double rows_per_s = 2.0;           ///< sustained rows per second
  double burst_rows = 20.0;          ///< rows that may be written at once after a quiet spell
};

struct AuditFilter {
  std::optional<std::string> actor;
};

/// The audit log of every table; entries are stamped with this server's `table` (audit_log.
/// table_name) so a shared archive tells the servers apart.
class AuditRepository {
 public:
  AuditRepository(Database& db, const std::string& table, AuditBounds bounds = {})
      : db_(db), table_(table), bounds_(bounds) {}

  /// Appends an entry in full (authenticated calls). Returns the new entry's id.
  std::int64_t append(const AuditEntry& entry);
  /// Appends an entry in the bounded form of AuditBounds (unauthenticated, refused calls).
  /// Returns the new id, or nullopt when the rate limit left the entry out.
  std::optional<std::int64_t> append_bounded(
      AuditEntry entry,
      std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  /// Entries append_bounded() has left out since the repository was created.
  [[nodiscard]] std::uint64_t left_out() const;
  /// Newest first.
  std::vector<AuditEntry> list(const Page& page, const AuditFilter& filter = {});
  std::int64_t count(const AuditFilter& filter = {});

 private:
  Database& db_;
  const std::string& table_;
  AuditBounds bounds_;
  mutable std::mutex bucket_mu_;
  double tokens_ = -1.0;  ///< < 0: not started (full bucket)
  std::chrono::steady_clock::time_point refilled_{};
  std::uint64_t left_out_ = 0;
  std::uint64_t left_out_unreported_ = 0;
};

}  // namespace shakelab::storage

#pragma once
/// @file
/// The audit log: who did what, when, with what outcome. Append-only. Not RT-safe.

#include <cstdint>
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

struct AuditFilter {
  std::optional<std::string> actor;
};

/// The audit log of every table; entries are stamped with this server's `table` (audit_log.
/// table_name) so a shared archive tells the servers apart.
class AuditRepository {
 public:
  AuditRepository(Database& db, const std::string& table) : db_(db), table_(table) {}

  /// Returns the new entry's id.
  std::int64_t append(const AuditEntry& entry);
  /// Newest first.
  std::vector<AuditEntry> list(const Page& page, const AuditFilter& filter = {});
  std::int64_t count(const AuditFilter& filter = {});

 private:
  Database& db_;
  const std::string& table_;
};

}  // namespace shakelab::storage

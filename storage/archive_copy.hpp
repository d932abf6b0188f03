#pragma once
/// @file
/// Copying a whole archive between backends (SQLite -> PostgreSQL and back), ids kept, signals
/// copied as stored (already compressed, never re-encoded), and the copy verified table by
/// table by row counts and SHA-256 checksums of every value. Not RT-safe; meant for the
/// `shakelab archive copy` command while no server writes the source (a source that is being
/// written is read from one consistent snapshot, so the copy is that moment's archive).

#include <cstdint>
#include <string>
#include <vector>

#include "storage/archive.hpp"

namespace shakelab::storage {

/// One table's row count and checksum (64 hex digits): SHA-256 over every row in key order,
/// each value encoded with its type, so equal checksums mean equal contents on any backend.
struct TableChecksum {
  std::string table;
  std::int64_t rows = 0;
  std::string sha256;
  bool operator==(const TableChecksum&) const = default;
};

struct CopyReport {
  std::vector<TableChecksum> source;       ///< read in the copy's snapshot
  std::vector<TableChecksum> destination;  ///< read back after the commit
  bool verified() const { return source == destination; }
};

/// Counts and checksums of every table of the archive, in one snapshot.
std::vector<TableChecksum> checksum_archive(Database& db);

/// Migrates both to the latest schema, then copies every row of `from` into `to`, which must
/// be empty (Conflict otherwise; a failed
/// copy leaves it empty: one transaction), then verifies. The caller checks
/// CopyReport::verified(). std::invalid_argument when both are the same database.
CopyReport copy_archive(Database& from, Database& to);

/// The columns the copy transfers, table by table (for the test that no column is forgotten).
std::vector<std::pair<std::string, std::vector<std::string>>> copied_columns();

}  // namespace shakelab::storage

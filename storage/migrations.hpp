#pragma once
/// @file
/// Numbered schema migrations, one set per dialect with the same numbers and names:
/// storage/migrations/{sqlite,postgresql}/NNN_description.sql, compiled into the library at
/// build time. The version lives in `PRAGMA user_version` (SQLite) or the table
/// shakelab_schema_version (PostgreSQL).

#include <span>
#include <string_view>

#include "storage/database.hpp"

namespace shakelab::storage {

/// One migration: the SQL script that takes the schema from version - 1 to version.
struct Migration {
  int version;            ///< 1, 2, 3, ... (the NNN prefix of the file)
  std::string_view name;  ///< file name, for messages
  std::string_view sql;   ///< the script
};

/// The migrations built into this binary for `dialect`, in version order.
std::span<const Migration> embedded_migrations(Dialect dialect);

/// Latest schema version this binary knows (the last embedded migration).
int latest_schema_version();

/// The database's schema version (0 when empty).
int schema_version(Database& db);

/// Applies the migrations with version in (current, target], each in its own transaction that
/// also sets the version, so a failure leaves the database at the last good version. Several
/// processes migrating one PostgreSQL archive at once take turns (an advisory lock), and each
/// step re-reads the version under it. Returns the number applied by this call. `target` < 0
/// means the last of `migrations`. Throws StorageError when the database is newer than
/// `migrations` know (a newer binary wrote it), when versions are not 1, 2, 3, ... in order, or
/// when a script fails (the message names the file).
int migrate(Database& db, std::span<const Migration> migrations, int target = -1);

/// migrate() with the embedded migrations of the database's dialect, to the latest version.
int migrate(Database& db);

}  // namespace shakelab::storage

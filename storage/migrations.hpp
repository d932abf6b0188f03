#pragma once
/// @file
/// Numbered schema migrations. The files storage/migrations/NNN_description.sql are compiled
/// into the library at build time; the schema version lives in `PRAGMA user_version`.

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

/// The migrations built into this binary, in version order.
std::span<const Migration> embedded_migrations();

/// Latest schema version this binary knows (the last embedded migration).
int latest_schema_version();

/// `PRAGMA user_version` of the database.
int schema_version(Database& db);

/// Applies the migrations with version in (current, target], each in its own transaction that
/// also sets user_version, so a failure leaves the database at the last good version. Returns
/// the number applied. `target` < 0 means the last of `migrations`. Throws StorageError when
/// the database is newer than `target` knows (a newer binary wrote it), when versions are not
/// 1, 2, 3, ... in order, or when a script fails (the message names the file).
int migrate(Database& db, std::span<const Migration> migrations, int target = -1);

/// migrate() with the embedded migrations, to the latest version.
int migrate(Database& db);

}  // namespace shakelab::storage

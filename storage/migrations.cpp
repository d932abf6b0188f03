#include "storage/migrations.hpp"

#include <string>

#include "storage/errors.hpp"

namespace shakelab::storage {

int latest_schema_version() {
  const auto migrations = embedded_migrations(Dialect::kSqlite);
  return migrations.empty() ? 0 : migrations.back().version;
}

int schema_version(Database& db) { return db.schema_version(); }

namespace {

void check_newer(Database& db, int current, int last) {
  if (current > last) {
    throw StorageError("database '" + db.location() + "' has schema version " +
                       std::to_string(current) + ", newer than this binary knows (" +
                       std::to_string(last) + ")");
  }
}

}  // namespace

int migrate(Database& db, std::span<const Migration> migrations, int target) {
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      throw StorageError("migration " + std::string(migrations[i].name) + " has version " +
                         std::to_string(migrations[i].version) + ", expected " +
                         std::to_string(i + 1) + " (versions must be 1, 2, 3, ... without gaps)");
    }
  }
  const int last = static_cast<int>(migrations.size());
  if (target < 0) target = last;
  if (target > last) {
    throw StorageError("migration target " + std::to_string(target) + " is beyond the latest " +
                       std::to_string(last));
  }
  auto lock = db.lock();
  const int start = db.schema_version();
  check_newer(db, start, last);
  int applied = 0;
  for (int v = start + 1; v <= target; ++v) {
    const Migration& m = migrations[static_cast<std::size_t>(v - 1)];
    Transaction t(db);
    db.lock_key("shakelab-migrate");
    const int current = db.schema_version();  // another server may have migrated meanwhile
    check_newer(db, current, last);
    if (current >= v) continue;
    try {
      db.exec(m.sql);
    } catch (const StorageError& e) {
      throw StorageError("migration " + std::string(m.name) + " failed: " + e.what(),
                         e.sqlite_code(), e.sqlstate());
    }
    // The schema change and its version number commit or roll back together.
    db.set_schema_version(v);
    t.commit();
    ++applied;
  }
  return applied;
}

int migrate(Database& db) { return migrate(db, embedded_migrations(db.dialect())); }

}  // namespace shakelab::storage

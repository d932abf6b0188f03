#include "storage/migrations.hpp"

#include <optional>
#include <string>
#include <string_view>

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

// A SQLite script that rebuilds a referenced table says so on its first line: foreign keys
// must be off while it runs (PRAGMA foreign_keys is a no-op inside a transaction, so it is
// switched around the transaction) and every reference is checked before the commit.
constexpr std::string_view kForeignKeysOff = "-- shakelab: foreign-keys-off";

bool needs_foreign_keys_off(Database& db, const Migration& m) {
  return db.dialect() == Dialect::kSqlite && m.sql.starts_with(kForeignKeysOff);
}

void check_foreign_keys(Database& db, const Migration& m) {
  auto s = db.prepare("PRAGMA foreign_key_check");
  if (s.step()) {
    throw StorageError("migration " + std::string(m.name) +
                       " left a dangling reference in table '" + s.column_text(0) + "' (row " +
                       s.column_text(1) + " -> '" + s.column_text(2) + "')");
  }
}

/// Foreign keys off for the scope of one migration; back on whatever happens.
class ForeignKeysOff {
 public:
  explicit ForeignKeysOff(Database& db) : db_(db) { db_.exec("PRAGMA foreign_keys = OFF"); }
  ~ForeignKeysOff() {
    try {
      db_.exec("PRAGMA foreign_keys = ON");
    } catch (...) {  // a destructor must not throw; the connection is unusable anyway then
    }
  }
  ForeignKeysOff(const ForeignKeysOff&) = delete;
  ForeignKeysOff& operator=(const ForeignKeysOff&) = delete;

 private:
  Database& db_;
};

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
    std::optional<ForeignKeysOff> fk_off;
    if (needs_foreign_keys_off(db, m)) fk_off.emplace(db);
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
    if (fk_off) check_foreign_keys(db, m);
    // The schema change and its version number commit or roll back together.
    db.set_schema_version(v);
    t.commit();
    ++applied;
  }
  return applied;
}

int migrate(Database& db) { return migrate(db, embedded_migrations(db.dialect())); }

}  // namespace shakelab::storage

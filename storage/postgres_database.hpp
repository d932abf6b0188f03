#pragma once
/// @file
/// The PostgreSQL backend of Database (libpq): a lab's shared archive, written by several
/// servers at once. Parameters and results travel in binary form, so a float64 comes back bit
/// for bit; each statement runs as one PQexecParams with its parameter types declared. A lost
/// connection is re-established before the next statement outside a transaction. Notices are
/// not printed. Not RT-safe.

#include <string>
#include <string_view>
#include <vector>

#include "storage/database.hpp"

struct pg_conn;

namespace shakelab::storage {

class PostgresDatabase final : public Database {
 public:
  /// Connects with a libpq URI (see open_database for what it may contain). Throws
  /// StorageError with libpq's message when the server cannot be reached or refuses.
  explicit PostgresDatabase(const std::string& url);
  ~PostgresDatabase() override;

  Dialect dialect() const override { return Dialect::kPostgres; }
  Statement prepare(std::string_view sql) override;
  void exec(std::string_view sql) override;
  int changes() const override { return changes_; }
  bool in_transaction() const override;
  void begin(bool snapshot) override;
  /// pg_advisory_xact_lock on a 64-bit hash of the current schema and `key`.
  void lock_key(std::string_view key) override;
  /// pg_try_advisory_lock; re-taken after a reconnection (StorageError if then refused).
  bool try_claim(std::string_view key) override;
  /// The row of table shakelab_schema_version (0 when the table does not exist yet).
  int schema_version() override;
  void set_schema_version(int version) override;
  /// pg_total_relation_size summed over the tables of the current schema.
  std::int64_t size_bytes() override;
  /// Page-checksum failures counted for this database, invalid indexes of the schema, and,
  /// when the amcheck extension is installed, bt_index_check of every B-tree index.
  std::string integrity_check() override;

  /// `?`/`?N` parameters to `$N`, leaving quoted literals and identifiers alone.
  static std::string translate_parameters(std::string_view sql);

 private:
  class Stmt;
  void ensure_connected();
  bool claim(const std::string& key);
  pg_conn* conn_ = nullptr;
  int changes_ = 0;
  std::vector<std::string> claims_;
};

}  // namespace shakelab::storage

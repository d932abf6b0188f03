#include "storage/postgres_database.hpp"

#include <libpq-fe.h>

#include <bit>
#include <cstring>
#include <string>
#include <vector>

#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

// Type OIDs of pg_type (stable since PostgreSQL 7).
constexpr Oid kBool = 16, kBytea = 17, kInt8 = 20, kInt2 = 21, kInt4 = 23, kText = 25,
              kFloat4 = 700, kFloat8 = 701;

std::string trimmed(const char* text) {
  std::string s = text != nullptr ? text : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

ConstraintError::Kind constraint_kind(const std::string& state) {
  if (state == "23505") return ConstraintError::Kind::kUnique;
  if (state == "23503") return ConstraintError::Kind::kForeignKey;
  if (state == "23514") return ConstraintError::Kind::kCheck;
  if (state == "23502") return ConstraintError::Kind::kNotNull;
  return ConstraintError::Kind::kOther;
}

// Throws for a failed result (and frees it); class 23 is an integrity constraint violation.
[[noreturn]] void throw_result(PGconn* conn, PGresult* res, std::string_view what) {
  const char* state_c = res != nullptr ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : nullptr;
  const std::string state = state_c != nullptr ? state_c : "";
  std::string msg(what);
  msg += ": ";
  msg += trimmed(res != nullptr ? PQresultErrorMessage(res) : PQerrorMessage(conn));
  if (!state.empty()) msg += " (sqlstate " + state + ")";
  PQclear(res);
  if (state.rfind("23", 0) == 0) throw ConstraintError(msg, constraint_kind(state), 0, state);
  throw StorageError(msg, 0, state);
}

void put_be64(std::string& out, std::uint64_t bits) {
  out.resize(8);
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((bits >> (56 - 8 * i)) & 0xffu);
}

std::uint64_t get_be(const char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

}  // namespace

// One execution of a statement: parameters collected by bind_*, executed on the first step(),
// rows read from the binary result.
class PostgresDatabase::Stmt final : public StatementImpl {
 public:
  Stmt(PostgresDatabase& db, std::string sql) : db_(db), sql_(std::move(sql)) {}
  ~Stmt() override { PQclear(result_); }

  void bind_int64(int index, std::int64_t value) override {
    put_be64(slot(index, kInt8), static_cast<std::uint64_t>(value));
  }
  void bind_double(int index, double value) override {
    put_be64(slot(index, kFloat8), std::bit_cast<std::uint64_t>(value));
  }
  void bind_text(int index, std::string_view text) override { slot(index, kText).assign(text); }
  void bind_blob(int index, std::span<const std::byte> bytes) override {
    slot(index, kBytea).assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  void bind_null(int index, NullType type) override {
    static constexpr Oid kOids[] = {kInt8, kFloat8, kText, kBytea};
    slot(index, kOids[static_cast<int>(type)]);
    null_[static_cast<std::size_t>(index - 1)] = true;
  }

  bool step() override {
    if (result_ == nullptr) execute();
    return ++row_ < rows_;
  }

  std::int64_t column_int64(int col) const override {
    const char* p = value(col);
    switch (PQftype(result_, col)) {
      case kBool:
        return p[0] != 0 ? 1 : 0;
      case kInt2:
        return static_cast<std::int16_t>(get_be(p, 2));
      case kInt4:
        return static_cast<std::int32_t>(get_be(p, 4));
      case kInt8:
        return static_cast<std::int64_t>(get_be(p, 8));
      case kFloat4:
      case kFloat8:
        return static_cast<std::int64_t>(column_double(col));
      default:
        throw type_error(col, "an integer");
    }
  }
  double column_double(int col) const override {
    const char* p = value(col);
    switch (PQftype(result_, col)) {
      case kFloat8:
        return std::bit_cast<double>(get_be(p, 8));
      case kFloat4:
        return std::bit_cast<float>(static_cast<std::uint32_t>(get_be(p, 4)));
      case kBool:
      case kInt2:
      case kInt4:
      case kInt8:
        return static_cast<double>(column_int64(col));
      default:
        throw type_error(col, "a float");
    }
  }
  std::string column_text(int col) const override {
    switch (PQftype(result_, col)) {
      case kBool:
      case kInt2:
      case kInt4:
      case kInt8:
        return std::to_string(column_int64(col));
      default:  // text, varchar, name, unknown: the binary form is the UTF-8 bytes
        return std::string(value(col), static_cast<std::size_t>(PQgetlength(result_, row_, col)));
    }
  }
  bool column_is_null(int col) const override { return PQgetisnull(result_, row_, col) != 0; }
  std::span<const std::byte> column_blob(int col) const override {
    const int n = PQgetlength(result_, row_, col);
    if (n <= 0) return {};
    return {reinterpret_cast<const std::byte*>(value(col)), static_cast<std::size_t>(n)};
  }
  void release() noexcept override { delete this; }

 private:
  std::string& slot(int index, Oid type) {
    if (index < 1 || index > 65535) {
      throw StorageError("parameter index " + std::to_string(index) + " out of range in \"" + sql_ +
                         "\"");
    }
    const auto i = static_cast<std::size_t>(index - 1);
    if (values_.size() <= i) {
      values_.resize(i + 1);
      types_.resize(i + 1, 0);
      null_.resize(i + 1, false);
    }
    types_[i] = type;
    null_[i] = false;
    values_[i].clear();
    return values_[i];
  }

  void execute() {
    db_.ensure_connected();
    const auto n = values_.size();
    std::vector<const char*> ptrs(n);
    std::vector<int> lengths(n), formats(n, 1);
    for (std::size_t i = 0; i < n; ++i) {
      // An empty value still needs a non-null pointer: libpq sends NULL for nullptr.
      ptrs[i] = null_[i] ? nullptr : values_[i].data();
      lengths[i] = static_cast<int>(values_[i].size());
    }
    PGresult* res = PQexecParams(db_.conn_, sql_.c_str(), static_cast<int>(n), types_.data(),
                                 ptrs.data(), lengths.data(), formats.data(), 1);
    const auto status = PQresultStatus(res);
    if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) {
      throw_result(db_.conn_, res, "executing \"" + sql_ + "\"");
    }
    const char* tuples = PQcmdTuples(res);
    if (tuples != nullptr && *tuples != '\0') db_.changes_ = std::stoi(tuples);
    result_ = res;
    rows_ = PQntuples(res);
  }

  const char* value(int col) const {
    if (result_ == nullptr || row_ < 0 || row_ >= rows_ || col < 0 || col >= PQnfields(result_)) {
      throw StorageError("column " + std::to_string(col) + " read outside a row of \"" + sql_ +
                         "\"");
    }
    // A NULL read as a number is 0, as SQLite does (callers ask column_is_null first).
    static const char kZeros[8] = {};
    if (PQgetisnull(result_, row_, col) != 0) return kZeros;
    return PQgetvalue(result_, row_, col);
  }

  StorageError type_error(int col, const char* wanted) const {
    return StorageError("column " + std::to_string(col) + " of \"" + sql_ + "\" has type oid " +
                        std::to_string(PQftype(result_, col)) + ", not " + wanted);
  }

  PostgresDatabase& db_;
  std::string sql_;
  std::vector<std::string> values_;
  std::vector<Oid> types_;
  std::vector<bool> null_;
  PGresult* result_ = nullptr;
  int rows_ = 0;
  int row_ = -1;
};

PostgresDatabase::PostgresDatabase(const std::string& url) : Database(url) {
  conn_ = PQconnectdb(url.c_str());
  if (PQstatus(conn_) != CONNECTION_OK) {
    const std::string msg =
        "connecting to archive '" + url + "': " + trimmed(PQerrorMessage(conn_));
    PQfinish(conn_);
    conn_ = nullptr;
    throw StorageError(msg);
  }
  // Notices (e.g. "relation already exists, skipping") are not errors: keep stderr clean.
  PQsetNoticeProcessor(
      conn_, [](void*, const char*) {}, nullptr);
  try {
    // A lock held by a stuck client must not hang a server forever (SQLite's busy_timeout).
    exec("SET lock_timeout = '30s'");
  } catch (...) {
    PQfinish(conn_);
    conn_ = nullptr;
    throw;
  }
}

PostgresDatabase::~PostgresDatabase() {
  // PQfinish returns before the server's backend has exited and dropped its session locks, so
  // a successor that claims the same table at once could still see the claim: release it here.
  if (!claims_.empty() && PQstatus(conn_) == CONNECTION_OK) {
    PQclear(PQexec(conn_, "SELECT pg_advisory_unlock_all()"));
  }
  PQfinish(conn_);
}

void PostgresDatabase::ensure_connected() {
  if (PQstatus(conn_) == CONNECTION_OK) return;
  // Inside a transaction the work so far is lost with the connection: the caller must see it.
  PQreset(conn_);
  if (PQstatus(conn_) != CONNECTION_OK) {
    throw StorageError("archive connection to '" + location() +
                       "' lost and not re-established: " + trimmed(PQerrorMessage(conn_)));
  }
  PQsetNoticeProcessor(
      conn_, [](void*, const char*) {}, nullptr);
  exec("SET lock_timeout = '30s'");
  for (const auto& key : claims_) {
    if (!claim(key)) {
      throw StorageError("archive connection re-established, but '" + key +
                         "' is now claimed by another server");
    }
  }
}

bool PostgresDatabase::claim(const std::string& key) {
  auto s = prepare(
      "SELECT pg_try_advisory_lock(hashtextextended(current_schema() || ':claim:' || ?, 0))");
  s.bind(1, key).step();
  return s.column_int64(0) != 0;
}

bool PostgresDatabase::try_claim(std::string_view key) {
  auto lock_guard = lock();
  const std::string k(key);
  if (!claim(k)) return false;
  claims_.push_back(k);
  return true;
}

std::string PostgresDatabase::translate_parameters(std::string_view sql) {
  std::string out;
  out.reserve(sql.size() + 8);
  int next = 0;
  char quote = 0;
  for (std::size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (quote != 0) {
      if (c == quote) quote = 0;  // a doubled quote re-enters at once: same result
      out += c;
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
      out += c;
      continue;
    }
    if (c != '?') {
      out += c;
      continue;
    }
    std::size_t j = i + 1;
    while (j < sql.size() && sql[j] >= '0' && sql[j] <= '9') ++j;
    if (j > i + 1) {
      next = std::stoi(std::string(sql.substr(i + 1, j - i - 1)));
      out += '$';
      out += sql.substr(i + 1, j - i - 1);
      i = j - 1;
    } else {
      out += '$' + std::to_string(++next);
    }
  }
  return out;
}

Statement PostgresDatabase::prepare(std::string_view sql) {
  return Statement(new Stmt(*this, translate_parameters(sql)));
}

void PostgresDatabase::exec(std::string_view sql) {
  ensure_connected();
  const std::string text(sql);
  PGresult* res = PQexec(conn_, text.c_str());
  const auto status = PQresultStatus(res);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    throw_result(conn_, res, "executing \"" + text + "\"");
  }
  // COMMIT of a transaction that had failed is answered ROLLBACK, not an error.
  const bool rolled_back = text == "COMMIT" && std::strcmp(PQcmdStatus(res), "ROLLBACK") == 0;
  PQclear(res);
  if (rolled_back)
    throw StorageError("COMMIT refused: the transaction had failed and was rolled back");
}

bool PostgresDatabase::in_transaction() const {
  const auto s = PQtransactionStatus(conn_);
  return s == PQTRANS_INTRANS || s == PQTRANS_INERROR || s == PQTRANS_ACTIVE;
}

void PostgresDatabase::begin(bool snapshot) {
  exec(snapshot ? "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY" : "BEGIN");
}

void PostgresDatabase::lock_key(std::string_view key) {
  auto lock_guard = lock();
  auto s =
      prepare("SELECT pg_advisory_xact_lock(hashtextextended(current_schema() || ':' || ?, 0))");
  s.bind(1, key).run();
}

int PostgresDatabase::schema_version() {
  auto lock_guard = lock();
  {
    // A scan of the catalog, not to_regclass(): its lookup goes through a cache that may still
    // hold "no such table" from before another server's migration committed.
    auto s = prepare(
        "SELECT EXISTS (SELECT 1 FROM pg_catalog.pg_tables WHERE schemaname = current_schema() "
        "AND tablename = 'shakelab_schema_version')");
    s.step();
    if (s.column_int64(0) == 0) return 0;
  }
  auto s = prepare("SELECT version FROM shakelab_schema_version");
  return s.step() ? static_cast<int>(s.column_int64(0)) : 0;
}

void PostgresDatabase::set_schema_version(int version) {
  exec(
      "CREATE TABLE IF NOT EXISTS shakelab_schema_version (version integer NOT NULL); "
      "DELETE FROM shakelab_schema_version; "
      "INSERT INTO shakelab_schema_version (version) VALUES (" +
      std::to_string(version) + ")");
}

std::int64_t PostgresDatabase::size_bytes() {
  auto lock_guard = lock();
  auto s = prepare(
      "SELECT coalesce(sum(pg_total_relation_size(c.oid)), 0)::bigint FROM pg_class c "
      "JOIN pg_namespace n ON n.oid = c.relnamespace "
      "WHERE n.nspname = current_schema() AND c.relkind = 'r'");
  s.step();
  return s.column_int64(0);
}

std::string PostgresDatabase::integrity_check() {
  auto lock_guard = lock();
  std::vector<std::string> problems;
  {
    // Page checksums (initdb --data-checksums) are verified as pages are read; the server
    // counts the failures per database.
    auto s = prepare(
        "SELECT coalesce(checksum_failures, 0)::bigint FROM pg_stat_database "
        "WHERE datname = current_database()");
    if (s.step() && s.column_int64(0) > 0) {
      problems.push_back(std::to_string(s.column_int64(0)) +
                         " page checksum failures in this database (pg_stat_database)");
    }
  }
  std::vector<std::string> btree_indexes;
  {
    // An index a crash or a failed CREATE INDEX left unusable is skipped by every query.
    auto s = prepare(
        "SELECT quote_ident(n.nspname) || '.' || quote_ident(c.relname), "
        "i.indisvalid AND i.indisready, a.amname::text FROM pg_index i "
        "JOIN pg_class c ON c.oid = i.indexrelid JOIN pg_namespace n ON n.oid = c.relnamespace "
        "JOIN pg_am a ON a.oid = c.relam WHERE n.nspname = current_schema() ORDER BY 1");
    while (s.step()) {
      if (s.column_int64(1) == 0) {
        problems.push_back("index " + s.column_text(0) + " is invalid (REINDEX it)");
      } else if (s.column_text(2) == "btree") {
        btree_indexes.push_back(s.column_text(0));
      }
    }
  }
  std::string amcheck_schema;
  {
    auto s = prepare(
        "SELECT quote_ident(n.nspname) FROM pg_extension e "
        "JOIN pg_namespace n ON n.oid = e.extnamespace WHERE e.extname = 'amcheck'");
    if (s.step()) amcheck_schema = s.column_text(0);
  }
  // amcheck (CREATE EXTENSION amcheck, by a superuser): the B-tree invariants of each index,
  // under the same lock as a plain read.
  for (const auto& index : amcheck_schema.empty() ? std::vector<std::string>{} : btree_indexes) {
    try {
      auto s = prepare("SELECT " + amcheck_schema + ".bt_index_check(CAST(? AS regclass))");
      s.bind(1, index).step();
    } catch (const StorageError& e) {
      problems.push_back("amcheck: " + std::string(e.what()));
    }
  }
  if (problems.empty()) return "ok";
  std::string out;
  for (const auto& p : problems) out += (out.empty() ? "" : "\n") + p;
  return out;
}

}  // namespace shakelab::storage

#include "storage/archive_copy.hpp"

#include <openssl/evp.h>

#include <bit>
#include <memory>
#include <stdexcept>

#include "storage/errors.hpp"
#include "storage/migrations.hpp"

namespace shakelab::storage {

namespace {

enum class Type { kInt, kReal, kText, kBlob };
struct Column {
  const char* name;
  Type type;
};
struct Table {
  const char* name;
  std::vector<Column> columns;
  int keys;   // the first `keys` columns are the primary key, in order
  int batch;  // rows per page (small for tables of large values)
};

constexpr Type I = Type::kInt, R = Type::kReal, T = Type::kText, B = Type::kBlob;

// In foreign-key order. A column added by a migration must be added here:
// test_archive_copy compares this list with the schema.
const std::vector<Table>& tables() {
  static const std::vector<Table> kTables{
      {"specs",
       {{"id", I},
        {"table_name", T},
        {"name", T},
        {"created_at", T},
        {"created_by", T},
        {"reference_kind", T},
        {"controller_kind", T},
        {"document", T},
        {"summary", T}},
       1,
       200},
      {"identifications",
       {{"id", I},
        {"table_name", T},
        {"status", T},
        {"request", T},
        {"created_at", T},
        {"started_at", T},
        {"finished_at", T},
        {"created_by", T},
        {"error", T},
        {"hydraulics", T},
        {"quality", T}},
       1,
       500},
      {"identification_spectra",
       {{"identification_id", I}, {"name", T}, {"kind", T}, {"data", B}},
       2,
       50},
      {"identification_approvals",
       {{"id", I},
        {"table_name", T},
        {"identification_id", I},
        {"approved_by", T},
        {"approved_at", T},
        {"superseded_at", T}},
       1,
       1000},
      {"runs",
       {{"id", I},
        {"table_name", T},
        {"spec_id", I},
        {"identification_id", I},
        {"status", T},
        {"level_db", R},
        {"request", T},
        {"created_at", T},
        {"started_at", T},
        {"finished_at", T},
        {"created_by", T},
        {"metrics", T},
        {"abort_reason", T},
        {"abort_detail", T},
        {"abort_time_s", R},
        {"error", T},
        {"signals_deleted_at", T}},
       1,
       500},
      {"run_signals",
       {{"run_id", I},
        {"name", T},
        {"dt_s", R},
        {"samples", I},
        {"codec", T},
        {"stored_bytes", I},
        {"data", B}},
       2,
       16},
      {"audit_log",
       {{"id", I},
        {"at", T},
        {"actor", T},
        {"role", T},
        {"action", T},
        {"target", T},
        {"outcome", I},
        {"detail", T},
        {"table_name", T}},
       1,
       2000},
      {"api_tokens",
       {{"id", I},
        {"name", T},
        {"role", T},
        {"hash", T},
        {"created_at", T},
        {"revoked_at", T},
        {"last_used_at", T}},
       1,
       1000},
  };
  return kTables;
}

std::string column_list(const Table& t, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += ", ";
    out += t.columns[static_cast<std::size_t>(i)].name;
  }
  return out;
}

// One page of rows after `last` (the key of the previous page's last row), in key order.
std::string page_sql(const Table& t, bool first) {
  const int n = static_cast<int>(t.columns.size());
  std::string sql = "SELECT " + column_list(t, n) + " FROM " + t.name;
  if (!first) {
    std::string params;
    for (int i = 0; i < t.keys; ++i) params += (i > 0 ? ", ?" : "?") + std::to_string(i + 1);
    sql += t.keys == 1 ? " WHERE " + column_list(t, 1) + " > " + params
                       : " WHERE (" + column_list(t, t.keys) + ") > (" + params + ")";
  }
  sql += " ORDER BY " + column_list(t, t.keys) + " LIMIT " + std::to_string(t.batch);
  return sql;
}

struct Key {
  std::int64_t id = 0;
  std::string name;  // second key column (text) of the composite keys
};

// Visits every row of `t` in key order, a page at a time (a PostgreSQL result is held in
// memory whole: paging bounds it for the tables of signals).
template <typename F>
void for_each_row(Database& db, const Table& t, F&& visit) {
  bool first = true;
  Key last;
  for (;;) {
    auto s = db.prepare(page_sql(t, first));
    if (!first) {
      s.bind(1, last.id);
      if (t.keys == 2) s.bind(2, last.name);
    }
    int rows = 0;
    while (s.step()) {
      visit(s);
      last.id = s.column_int64(0);
      if (t.keys == 2) last.name = s.column_text(1);
      ++rows;
    }
    if (rows < t.batch) return;
    first = false;
  }
}

class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw StorageError("SHA-256 unavailable");
    }
  }
  void add(const void* data, std::size_t n) { EVP_DigestUpdate(ctx_.get(), data, n); }
  void add_u64(std::uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    add(b, 8);
  }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_.get(), md, &n);
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < n; ++i) {
      out += digits[md[i] >> 4];
      out += digits[md[i] & 15];
    }
    return out;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};

void hash_row(Sha256& h, const Table& t, const Statement& s) {
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const int col = static_cast<int>(c);
    const unsigned char tag = s.column_is_null(col) ? 0 : 1 + static_cast<int>(t.columns[c].type);
    h.add(&tag, 1);
    switch (tag == 0 ? Type::kInt : t.columns[c].type) {
      case Type::kInt:
        if (tag != 0) h.add_u64(static_cast<std::uint64_t>(s.column_int64(col)));
        break;
      case Type::kReal:
        h.add_u64(std::bit_cast<std::uint64_t>(s.column_double(col)));
        break;
      case Type::kText: {
        const std::string text = s.column_text(col);
        h.add_u64(text.size());
        h.add(text.data(), text.size());
        break;
      }
      case Type::kBlob: {
        const auto blob = s.column_blob(col);
        h.add_u64(blob.size());
        h.add(blob.data(), blob.size());
        break;
      }
    }
  }
}

void copy_value(const Table& t, const Statement& in, Statement& out, std::size_t c) {
  const int col = static_cast<int>(c);
  const Type type = t.columns[c].type;
  if (in.column_is_null(col)) {
    static constexpr StatementImpl::NullType kNull[] = {
        StatementImpl::NullType::kInt64, StatementImpl::NullType::kDouble,
        StatementImpl::NullType::kText, StatementImpl::NullType::kBlob};
    out.bind_null(col + 1, kNull[static_cast<int>(type)]);
    return;
  }
  switch (type) {
    case Type::kInt:
      out.bind(col + 1, in.column_int64(col));
      break;
    case Type::kReal:
      out.bind(col + 1, in.column_double(col));
      break;
    case Type::kText:
      out.bind(col + 1, in.column_text(col));
      break;
    case Type::kBlob:
      out.bind_blob(col + 1, in.column_blob(col));
      break;
  }
}

std::vector<TableChecksum> checksum_in_transaction(Database& db) {
  std::vector<TableChecksum> out;
  for (const Table& t : tables()) {
    Sha256 h;
    std::int64_t rows = 0;
    for_each_row(db, t, [&](const Statement& s) {
      hash_row(h, t, s);
      ++rows;
    });
    out.push_back({t.name, rows, h.hex()});
  }
  return out;
}

}  // namespace

std::vector<TableChecksum> checksum_archive(Database& db) {
  Transaction snapshot(db, Transaction::Mode::kSnapshot);
  auto out = checksum_in_transaction(db);
  snapshot.commit();
  return out;
}

CopyReport copy_archive(Database& from, Database& to) {
  if (&from == &to || (from.location() == to.location() && from.location() != ":memory:")) {
    throw std::invalid_argument("archive copy: source and destination are the same database");
  }
  // Both at the latest schema, so that the column lists below match both.
  migrate(from);
  migrate(to);
  CopyReport report;
  Transaction snapshot(from, Transaction::Mode::kSnapshot);
  {
    Transaction t(to);
    for (const Table& table : tables()) {
      auto s = to.prepare(std::string("SELECT count(*) FROM ") + table.name);
      s.step();
      if (s.column_int64(0) != 0) {
        throw Conflict("archive copy: destination " + to.location() + " is not empty (table " +
                       table.name + " has " + std::to_string(s.column_int64(0)) + " rows)");
      }
    }
    for (const Table& table : tables()) {
      const int n = static_cast<int>(table.columns.size());
      std::string params;
      for (int i = 0; i < n; ++i) params += i > 0 ? ", ?" : "?";
      const std::string insert = std::string("INSERT INTO ") + table.name + " (" +
                                 column_list(table, n) + ") VALUES (" + params + ")";
      for_each_row(from, table, [&](const Statement& row) {
        auto out = to.prepare(insert);
        for (std::size_t c = 0; c < table.columns.size(); ++c) copy_value(table, row, out, c);
        out.run();
      });
      // Identities continue after the copied ids (SQLite's rowids do so by themselves).
      if (to.dialect() == Dialect::kPostgres && table.keys == 1) {
        to.exec(std::string("SELECT setval(pg_get_serial_sequence('") + table.name +
                "', 'id'), coalesce(max(id), 1), max(id) IS NOT NULL) FROM " + table.name);
      }
    }
    t.commit();
  }
  report.source = checksum_in_transaction(from);
  snapshot.commit();
  report.destination = checksum_archive(to);
  return report;
}

std::vector<std::pair<std::string, std::vector<std::string>>> copied_columns() {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const Table& t : tables()) {
    std::vector<std::string> names;
    for (const Column& c : t.columns) names.emplace_back(c.name);
    out.emplace_back(t.name, std::move(names));
  }
  return out;
}

}  // namespace shakelab::storage

#include "storage/ownership.hpp"

#include "storage/errors.hpp"

namespace shakelab::storage::detail {

std::optional<std::string> table_param(const TableSelector& selector, const std::string& own) {
  if (selector.empty()) return own;
  if (selector == kAllTables) return std::nullopt;
  validate_table_name(selector);
  return selector;
}

std::string owner_of(Database& db, std::string_view sql_table, std::int64_t id,
                     const std::string& what) {
  auto lock = db.lock();
  auto s = db.prepare("SELECT table_name FROM " + std::string(sql_table) + " WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) throw NotFound(what + " does not exist");
  return s.column_text(0);
}

void require_own(const std::string& owner, const std::string& own, const std::string& what) {
  if (owner != own) {
    throw ForeignTable(what + " belongs to table '" + owner + "'; this server is table '" + own +
                       "' and may only read the records of other tables");
  }
}

std::string own_status(Database& db, std::string_view sql_table, std::int64_t id,
                       const std::string& own, const std::string& what) {
  auto lock = db.lock();
  auto s = db.prepare("SELECT table_name, status FROM " + std::string(sql_table) + " WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) throw NotFound(what + " does not exist");
  require_own(s.column_text(0), own, what);
  return s.column_text(1);
}

}  // namespace shakelab::storage::detail

#pragma once
/// @file
/// Internal to storage/: which table's records a query covers, and the checks that keep the
/// records of another table read-only.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage::detail {

/// The value bound to `(?N IS NULL OR table_name = ?N)`: the own table for "", NULL for "*",
/// else the name (validated).
std::optional<std::string> table_param(const TableSelector& selector, const std::string& own);

/// The table a row of `sql_table` (specs, identifications, runs) belongs to; NotFound naming
/// `what` (e.g. "run 12") when there is no such row.
std::string owner_of(Database& db, std::string_view sql_table, std::int64_t id,
                     const std::string& what);

/// Throws ForeignTable unless `owner` == `own`.
void require_own(const std::string& owner, const std::string& own, const std::string& what);

/// The status of a row of `sql_table` that this table may change: NotFound when missing,
/// ForeignTable when another table's.
std::string own_status(Database& db, std::string_view sql_table, std::int64_t id,
                       const std::string& own, const std::string& what);

}  // namespace shakelab::storage::detail

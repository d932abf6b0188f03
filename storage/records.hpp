#pragma once
/// @file
/// Plain records exchanged with the repositories, and the status enumerations of the archive.
/// Documents (JSON produced by the server) are opaque text here. Times are RFC 3339 UTC text.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shakelab::storage {

/// A page of a list: at most `limit` rows after skipping `offset`. Lists are newest first
/// (descending id). Negative values throw std::invalid_argument.
struct Page {
  std::int64_t limit = 50;
  std::int64_t offset = 0;
};

/// The table name of records made before the fleet (schema 3) and of a server not given one.
inline constexpr std::string_view kDefaultTableName = "table-1";
/// As a listing's table selector: every table's records.
inline constexpr std::string_view kAllTables = "*";

/// Which table's records a listing covers: "" this archive's own table, "*" all tables,
/// otherwise the table of that name.
using TableSelector = std::string;

enum class IdentificationStatus { kQueued, kRunning, kCompleted, kAborted, kFailed, kInterrupted };
enum class RunStatus { kQueued, kRunning, kCompleted, kAborted, kFailed, kInterrupted };
enum class Role { kViewer, kOperator, kEngineer };

/// Names as stored and as the API spells them: "queued", "running", ...
std::string_view to_string(IdentificationStatus status);
std::string_view to_string(RunStatus status);
std::string_view to_string(Role role);

/// Inverse of to_string; throws std::invalid_argument naming the unknown text.
IdentificationStatus parse_identification_status(std::string_view text);
RunStatus parse_run_status(std::string_view text);
Role parse_role(std::string_view text);

/// Throws std::invalid_argument for a negative limit or offset.
void validate(const Page& page);

/// A table name is 1..64 characters of A-Z a-z 0-9 . _ - (it appears in URLs, file names and
/// log lines). Throws std::invalid_argument saying what is wrong.
void validate_table_name(std::string_view name);

}  // namespace shakelab::storage

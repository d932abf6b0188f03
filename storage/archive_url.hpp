#pragma once
/// @file
/// The two texts from outside that name a part of the archive, parsed without opening anything:
/// an archive location (`--archive`, `server.archive`) and a listing's table selector
/// (`?table=`). Both throw std::invalid_argument with a printable-ASCII message that never
/// repeats a password. Not RT-safe (allocates); thread-safe (no shared state).

#include <string>
#include <string_view>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage {

/// Where an archive location points: the backend and what it is opened with (a SQLite path, or
/// the libpq connection URI as given).
struct ArchiveLocation {
  Dialect dialect;
  std::string location;
};

/// Parses the locations open_database() accepts (see there). A PostgreSQL URL is read by
/// libpq's own parser, so a password is found wherever libpq would find one (the user info,
/// a percent-encoded `password` parameter); such a URL, a URL libpq cannot parse, an unknown
/// scheme, an empty location and a NUL byte are refused.
ArchiveLocation parse_archive_url(const std::string& url);

/// A listing's `?table=` as given: "" (this server's table), "*" (every table) or one table's
/// name (validate_table_name). The result is the text unchanged.
TableSelector parse_table_selector(std::string_view text);

}  // namespace shakelab::storage

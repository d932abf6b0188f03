#pragma once
/// @file
/// The archive's own routes: retention (DELETE /api/v1/runs/{id}), netCDF-4 exports of runs and
/// identifications, and the archive's figures for /metrics. They read and write the archive
/// directly; the lab (which owns jobs) is not involved: storage refuses to delete the signals of
/// a run that has not finished and any write to another table's records.

#include <string>

#include "server/http/router.hpp"
#include "storage/archive.hpp"
#include "storage/records.hpp"

namespace shakelab::exporting {

/// The `table` query parameter of the listings: "" this server's table, "*" all tables, or a
/// table name; a malformed name is a 400 naming query.table.
storage::TableSelector table_query(const std::string& value);

/// Adds DELETE /api/v1/runs/{id} (engineer; its audit entry says what was freed),
/// GET /api/v1/runs/{id}/export and GET /api/v1/identifications/{id}/export (viewer;
/// ?format=netcdf, the default and only one), and GET /api/v1/tables (viewer: the fleet's
/// tables in this archive, with their record counts).
void register_archive_routes(server::http::Router& router, storage::Archive& archive);

/// Prometheus text: shakelab_archive_size_bytes, shakelab_archive_runs,
/// shakelab_archive_signal_raw_bytes, shakelab_archive_signal_stored_bytes.
std::string archive_metrics_text(storage::Archive& archive);

}  // namespace shakelab::exporting

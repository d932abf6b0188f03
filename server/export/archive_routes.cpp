#include "server/export/archive_routes.hpp"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "api/problem.hpp"
#include "api/query.hpp"
#include "server/export/archive_export.hpp"
#include "server/metrics/prometheus.hpp"
#include "storage/archive_url.hpp"
#include "storage/errors.hpp"

namespace shakelab::exporting {

namespace {

using server::http::RequestContext;
using server::http::Response;

std::string query(const RequestContext& c, const char* name) {
  return c.query.get(name).value_or("");
}

std::int64_t id_of(const RequestContext& c, const char* what) {
  return api::parse_id(c.params.at("id"), what);
}

void require_netcdf(const RequestContext& c) {
  const std::string f = query(c, "format");
  if (!f.empty() && f != "netcdf") {
    throw api::validation("query.format", "format must be netcdf (got '" + f + "')");
  }
}

Response file_response(const RequestContext& c, const std::vector<std::byte>& bytes,
                       const std::string& filename) {
  Response res = server::http::text_response(
      c.req, server::http::bhttp::status::ok,
      std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
      "application/x-netcdf");
  res.set(server::http::bhttp::field::content_disposition,
          "attachment; filename=\"" + filename + "\"");
  return res;
}

// What a deletion freed, for the audit entry of DELETE /api/v1/runs/{id}.
std::string freed_text(const storage::SignalsRemoved& removed, std::int64_t run_id,
                       storage::Archive& archive) {
  if (removed.runs == 0) {
    const auto run = archive.runs().get(run_id);
    return "signals of run " + std::to_string(run_id) + " already deleted at " +
           (run ? run->signals_deleted_at.value_or("?") : "?") + "; nothing freed";
  }
  return "signals of run " + std::to_string(run_id) +
         " deleted: " + std::to_string(removed.signals) + " signals, " +
         std::to_string(removed.stored_bytes) + " bytes stored (" +
         std::to_string(removed.raw_bytes) + " bytes raw) freed";
}

}  // namespace

storage::TableSelector table_query(const std::string& value) {
  try {
    return storage::parse_table_selector(value);
  } catch (const std::invalid_argument& e) {
    throw api::bad_request(std::string("query.table: ") + e.what() + " (or '*' for all tables)");
  }
}

void register_archive_routes(server::http::Router& r, storage::Archive& archive) {
  using server::http::Role;
  r.add("DELETE", "/api/v1/runs/{id}", Role::kEngineer, [&archive](RequestContext& c) {
    const auto id = id_of(c, "run");
    try {
      const auto removed = archive.runs().remove_signals(id, storage::now_rfc3339());
      c.audit_detail = freed_text(removed, id, archive);
      spdlog::info("run {}: {} (by {})", id, c.audit_detail, c.caller.name);
    } catch (const storage::NotFound&) {
      throw api::not_found("run " + std::to_string(id) + " does not exist");
    } catch (const storage::Conflict& e) {
      throw api::conflict(e.what());
    }
    Response res{server::http::bhttp::status::no_content, c.req.version()};
    res.keep_alive(c.req.keep_alive());
    res.prepare_payload();
    return res;
  });
  r.add("GET", "/api/v1/tables", Role::kViewer, [&archive](RequestContext& c) {
    nlohmann::json items = nlohmann::json::array();
    for (const auto& t : archive.tables()) {
      items.push_back({{"name", t.name},
                       {"this_server", t.name == archive.table_name()},
                       {"specs", t.specs},
                       {"identifications", t.identifications},
                       {"runs", t.runs},
                       {"last_activity_at", t.last_activity_at ? nlohmann::json(*t.last_activity_at)
                                                               : nlohmann::json()}});
    }
    return server::http::json_response(
        c.req, server::http::bhttp::status::ok,
        nlohmann::json{{"this_table", archive.table_name()}, {"items", std::move(items)}}.dump());
  });
  r.add("GET", "/api/v1/runs/{id}/export", Role::kViewer,
        [&archive](RequestContext& c) {
          require_netcdf(c);
          const auto id = id_of(c, "run");
          const auto run = archive.runs().get(id);
          if (!run) throw api::not_found("run " + std::to_string(id) + " does not exist");
          if (run->status == storage::RunStatus::kQueued ||
              run->status == storage::RunStatus::kRunning) {
            throw api::conflict("run " + std::to_string(id) +
                                " has not finished; it can be exported once it has");
          }
          const auto ds =
              run_dataset(*run, archive.specs().get(run->spec_id), archive.runs().get_signals(id));
          return file_response(c, to_netcdf4(ds),
                               "shakelab-" + run->table_name + "-run" + std::to_string(id) + ".nc");
        },
        {"format"});
  r.add("GET", "/api/v1/identifications/{id}/export", Role::kViewer,
        [&archive](RequestContext& c) {
          require_netcdf(c);
          const auto id = id_of(c, "identification");
          const auto ident = archive.identifications().get(id);
          if (!ident)
            throw api::not_found("identification " + std::to_string(id) + " does not exist");
          const auto ds = identification_dataset(*ident, archive.identifications().get_spectra(id));
          return file_response(
              c, to_netcdf4(ds),
              "shakelab-" + ident->table_name + "-identification" + std::to_string(id) + ".nc");
        },
        {"format"});
}

std::string archive_metrics_text(storage::Archive& archive) {
  const auto s = archive.stats();
  server::metrics::PrometheusText p;
  p.gauge("shakelab_archive_size_bytes", s.database_bytes,
          "Bytes the archive's tables occupy (all tables).");
  p.gauge("shakelab_archive_runs", s.runs);
  p.gauge("shakelab_archive_signal_raw_bytes", s.signal_raw_bytes,
          "Stored signals as raw float64.");
  p.gauge("shakelab_archive_signal_stored_bytes", s.signal_stored_bytes,
          "Stored signals after compression.");
  return p.str();
}

}  // namespace shakelab::exporting

#include "server/http/routes.hpp"

#include <limits>
#include <memory>
#include <vector>

#include "api/json_body.hpp"
#include "api/mapping.hpp"
#include "api/media_type.hpp"
#include "api/openapi.hpp"
#include "api/prediction_view.hpp"
#include "api/problem.hpp"
#include "server/export/archive_routes.hpp"
#include "server/http/request_metrics.hpp"
#include "server/http/token_routes.hpp"
#include "server/lab/lab.hpp"
#include "server/report/report_data.hpp"
#include "server/report/report_page.hpp"

namespace shakelab::server::http {
using bhttp::status;
using nlohmann::json;

namespace {

/// A JSON request body: 415 unless the media type is application/json or +json (RFC 9110,
/// api/media_type.hpp); an empty body is null.
json body_of(const RequestContext& c) {
  const auto ct = c.req.find(bhttp::field::content_type);
  const std::string& body = c.req.body();
  if (body.empty()) return nullptr;
  if (ct == c.req.end() || c.req.count(bhttp::field::content_type) != 1 ||
      !api::is_json_media_type(std::string_view(ct->value().data(), ct->value().size())))
    throw api::unsupported_media_type(ct == c.req.end() ? "" : std::string(ct->value()));
  return api::parse_body(body);
}

Response ok(const RequestContext& c, const json& j, status s = status::ok) {
  // Archived text (token names, ...) may predate UTF-8 checks: replace, never throw.
  return json_response(c.req, s, j.dump(-1, ' ', false, json::error_handler_t::replace));
}

std::int64_t id_of(const RequestContext& c, const char* resource) {
  return api::parse_id(c.params.at("id"), resource);
}

// The listings' ?table= (this server's table when absent).
storage::TableSelector table_of(const RequestContext& c) {
  return exporting::table_query(c.query.get("table").value_or(""));
}

// Handlers: captureless, so the table below is a constant.
Response health(RouteDeps& d, RequestContext& c) {
  return ok(c, api::health_to_json(SHAKELAB_VERSION, d.lab.plant_kind()));
}
Response openapi(RouteDeps&, RequestContext& c) { return ok(c, api::openapi_document()); }
Response whoami(RouteDeps&, RequestContext& c) {
  return ok(c, json{{"name", c.caller.name}, {"role", role_name(c.caller.role)}});
}
Response metrics(RouteDeps& d, RequestContext& c) {
  return text_response(
      c.req, status::ok,
      d.metrics.text() + d.lab.views().metrics_text() + exporting::archive_metrics_text(d.archive),
      "text/plain; version=0.0.4");
}
Response table(RouteDeps& d, RequestContext& c) { return ok(c, d.lab.views().table()); }
Response reset_table(RouteDeps& d, RequestContext& c) { return ok(c, d.lab.reset_table()); }

Response create_spec(RouteDeps& d, RequestContext& c) {
  const json body = body_of(c);
  if (!body.is_object()) throw api::validation("/", "the specification must be a JSON object");
  return ok(c, d.lab.create_spec(body, c.caller), status::created);
}
Response list_specs(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.views().specs(api::parse_pagination(c.query), table_of(c)));
}
Response get_spec(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.views().spec(id_of(c, "spec")));
}
Response spec_prediction(RouteDeps& d, RequestContext& c) {
  // level_db is signed, which Query::number does not take: the values go to the prediction's
  // own strict parser (whole string, finite, in range).
  return ok(c, d.lab.prediction(id_of(c, "spec"), api::parse_prediction_query(
                                                      c.query.get("identification_id").value_or(""),
                                                      c.query.get("level_db").value_or(""))));
}
Response delete_spec(RouteDeps& d, RequestContext& c) {
  d.lab.delete_spec(id_of(c, "spec"));
  Response res{status::no_content, c.req.version()};
  res.keep_alive(c.req.keep_alive());
  res.prepare_payload();
  return res;
}

Response start_identification(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.start_identification(body_of(c), c.caller), status::accepted);
}
Response list_identifications(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.views().identifications(api::parse_pagination(c.query), table_of(c)));
}
Response get_identification(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.views().identification(id_of(c, "identification")));
}
Response frf(RouteDeps& d, RequestContext& c) {
  const auto decimate = c.query.integer("decimate", 1, 100000).value_or(1);
  return ok(c, d.lab.views().frf(id_of(c, "identification"), static_cast<int>(decimate)));
}
Response approve(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.approve(id_of(c, "identification"), c.caller));
}
Response abort_identification(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.abort_identification(id_of(c, "identification")), status::accepted);
}

Response start_run(RouteDeps& d, RequestContext& c) {
  const json body = body_of(c);
  return ok(c, d.lab.start_run(body, c.caller), status::accepted);
}
Response list_runs(RouteDeps& d, RequestContext& c) {
  const auto spec = c.query.integer("spec_id", 1, std::numeric_limits<std::int64_t>::max());
  return ok(c, d.lab.views().runs(api::parse_pagination(c.query), spec, table_of(c)));
}
Response get_run(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.views().run(id_of(c, "run")));
}
Response run_signals(RouteDeps& d, RequestContext& c) {
  const auto id = id_of(c, "run");
  const auto sq = api::parse_signal_query(c.query);
  const auto set = d.lab.views().run_signals(id, sq.names);
  if (sq.csv)
    return text_response(c.req, status::ok, api::signals_to_csv(set, sq.names, sq.decimate),
                         "text/csv");
  return ok(c, api::signals_to_json(set, sq.names, sq.decimate));
}
Response run_report(RouteDeps& d, RequestContext& c) {
  const auto id = id_of(c, "run");
  Response res = text_response(
      c.req, status::ok, report::render_report(report::gather_report(d.lab, id), SHAKELAB_VERSION),
      "text/html; charset=utf-8");
  // The page is self-contained: no script runs and nothing is fetched, whatever a name holds.
  res.set("Content-Security-Policy",
          "default-src 'none'; style-src 'unsafe-inline'; img-src data:");
  res.set(bhttp::field::content_disposition,
          "inline; filename=\"shakelab-run" + std::to_string(id) + "-report.html\"");
  return res;
}
Response abort_run(RouteDeps& d, RequestContext& c) {
  return ok(c, d.lab.abort_run(id_of(c, "run")), status::accepted);
}

constexpr std::array<RouteDef, 26> kRoutes{{
    {"GET", "/api/v1/health", Role::kNone, health},
    {"GET", "/api/v1/openapi.json", Role::kNone, openapi},
    {"GET", "/api/v1/whoami", Role::kViewer, whoami},
    {"GET", "/metrics", Role::kViewer, metrics},
    // Table
    {"GET", "/api/v1/table", Role::kViewer, table},
    {"POST", "/api/v1/table/reset", Role::kOperator, reset_table},
    // Specs
    {"POST", "/api/v1/specs", Role::kOperator, create_spec},
    {"GET", "/api/v1/specs", Role::kViewer, list_specs, {"limit", "offset", "table"}},
    {"GET", "/api/v1/specs/{id}", Role::kViewer, get_spec},
    {"GET",
     "/api/v1/specs/{id}/prediction",
     Role::kViewer,
     spec_prediction,
     {"identification_id", "level_db"}},
    {"DELETE", "/api/v1/specs/{id}", Role::kOperator, delete_spec},
    // Identifications
    {"POST", "/api/v1/identifications", Role::kOperator, start_identification},
    {"GET",
     "/api/v1/identifications",
     Role::kViewer,
     list_identifications,
     {"limit", "offset", "table"}},
    {"GET", "/api/v1/identifications/{id}", Role::kViewer, get_identification},
    {"GET", "/api/v1/identifications/{id}/frf", Role::kViewer, frf, {"decimate"}},
    {"POST", "/api/v1/identifications/{id}/approve", Role::kEngineer, approve},
    {"POST", "/api/v1/identifications/{id}/abort", Role::kOperator, abort_identification},
    // Runs
    {"POST", "/api/v1/runs", Role::kOperator, start_run},
    {"GET", "/api/v1/runs", Role::kViewer, list_runs, {"limit", "offset", "spec_id", "table"}},
    {"GET", "/api/v1/runs/{id}", Role::kViewer, get_run},
    {"GET",
     "/api/v1/runs/{id}/signals",
     Role::kViewer,
     run_signals,
     {"names", "decimate", "format"}},
    {"GET", "/api/v1/runs/{id}/report", Role::kViewer, run_report},
    {"POST", "/api/v1/runs/{id}/abort", Role::kOperator, abort_run},
    // Tokens (server/http/token_routes)
    {"GET", "/api/v1/tokens", Role::kEngineer, list_tokens, {"limit", "offset"}},
    {"GET", "/api/v1/tokens/{id}", Role::kEngineer, get_token},
    {"DELETE", "/api/v1/tokens/{id}", Role::kEngineer, revoke_token},
}};

}  // namespace

std::span<const RouteDef> route_table() { return kRoutes; }

void register_routes(Router& r, lab::Lab& lab, RequestMetrics& metrics, std::size_t,
                     storage::Archive& archive, TokenAdmin& tokens) {
  exporting::register_archive_routes(r, archive);
  // The router keeps the handlers for the service's lifetime, as it does lab and metrics.
  auto deps = std::make_shared<RouteDeps>(RouteDeps{lab, metrics, archive, tokens});
  for (const RouteDef& def : kRoutes) {
    std::vector<std::string_view> query;
    for (auto q : def.query)
      if (!q.empty()) query.push_back(q);
    r.add(
        std::string(def.method), std::string(def.path), def.min_role,
        [deps, h = def.handler](RequestContext& c) { return h(*deps, c); }, query);
  }
}

}  // namespace shakelab::server::http

#include "server/http/routes.hpp"

#include <limits>

#include "api/json_body.hpp"
#include "api/mapping.hpp"
#include "api/media_type.hpp"
#include "api/openapi.hpp"
#include "api/problem.hpp"
#include "server/export/archive_routes.hpp"
#include "server/http/request_metrics.hpp"
#include "server/lab/lab.hpp"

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

}  // namespace

void register_routes(Router& r, lab::Lab& lab, RequestMetrics& metrics, std::size_t,
                     storage::Archive& archive) {
  exporting::register_archive_routes(r, archive);
  r.add("GET", "/api/v1/health", Role::kNone, [&lab](RequestContext& c) {
    return ok(c, api::health_to_json(SHAKELAB_VERSION, lab.plant_kind()));
  });
  r.add("GET", "/api/v1/openapi.json", Role::kNone,
        [](RequestContext& c) { return ok(c, api::openapi_document()); });
  r.add("GET", "/api/v1/whoami", Role::kViewer, [](RequestContext& c) {
    const char* role = c.caller.role == Role::kEngineer   ? "engineer"
                       : c.caller.role == Role::kOperator ? "operator"
                                                          : "viewer";
    return ok(c, json{{"name", c.caller.name}, {"role", role}});
  });
  r.add("GET", "/metrics", Role::kViewer, [&lab, &metrics, &archive](RequestContext& c) {
    return text_response(
        c.req, status::ok,
        metrics.text() + lab.views().metrics_text() + exporting::archive_metrics_text(archive),
        "text/plain; version=0.0.4");
  });

  // Table
  r.add("GET", "/api/v1/table", Role::kViewer,
        [&lab](RequestContext& c) { return ok(c, lab.views().table()); });
  r.add("POST", "/api/v1/table/reset", Role::kOperator,
        [&lab](RequestContext& c) { return ok(c, lab.reset_table()); });

  // Specs
  r.add("POST", "/api/v1/specs", Role::kOperator, [&lab](RequestContext& c) {
    const json body = body_of(c);
    if (!body.is_object()) throw api::validation("/", "the specification must be a JSON object");
    return ok(c, lab.create_spec(body, c.caller), status::created);
  });
  r.add("GET", "/api/v1/specs", Role::kViewer,
        [&lab](RequestContext& c) {
          return ok(c, lab.views().specs(api::parse_pagination(c.query), table_of(c)));
        },
        {"limit", "offset", "table"});
  r.add("GET", "/api/v1/specs/{id}", Role::kViewer,
        [&lab](RequestContext& c) { return ok(c, lab.views().spec(id_of(c, "spec"))); });
  r.add("GET", "/api/v1/specs/{id}/prediction", Role::kViewer,
        [&lab](RequestContext& c) {
          // level_db is signed, which Query::number does not take: the values go to the
          // prediction's own strict parser (whole string, finite, in range).
          return ok(
              c, lab.prediction(id_of(c, "spec"), api::parse_prediction_query(
                                                      c.query.get("identification_id").value_or(""),
                                                      c.query.get("level_db").value_or(""))));
        },
        {"identification_id", "level_db"});
  r.add("DELETE", "/api/v1/specs/{id}", Role::kOperator, [&lab](RequestContext& c) {
    lab.delete_spec(id_of(c, "spec"));
    Response res{status::no_content, c.req.version()};
    res.keep_alive(c.req.keep_alive());
    res.prepare_payload();
    return res;
  });

  // Identifications
  r.add("POST", "/api/v1/identifications", Role::kOperator, [&lab](RequestContext& c) {
    return ok(c, lab.start_identification(body_of(c), c.caller), status::accepted);
  });
  r.add("GET", "/api/v1/identifications", Role::kViewer,
        [&lab](RequestContext& c) {
          return ok(c, lab.views().identifications(api::parse_pagination(c.query), table_of(c)));
        },
        {"limit", "offset", "table"});
  r.add("GET", "/api/v1/identifications/{id}", Role::kViewer, [&lab](RequestContext& c) {
    return ok(c, lab.views().identification(id_of(c, "identification")));
  });
  r.add("GET", "/api/v1/identifications/{id}/frf", Role::kViewer,
        [&lab](RequestContext& c) {
          const auto decimate = c.query.integer("decimate", 1, 100000).value_or(1);
          return ok(c, lab.views().frf(id_of(c, "identification"), static_cast<int>(decimate)));
        },
        {"decimate"});
  r.add("POST", "/api/v1/identifications/{id}/approve", Role::kEngineer, [&lab](RequestContext& c) {
    return ok(c, lab.approve(id_of(c, "identification"), c.caller));
  });
  r.add("POST", "/api/v1/identifications/{id}/abort", Role::kOperator, [&lab](RequestContext& c) {
    return ok(c, lab.abort_identification(id_of(c, "identification")), status::accepted);
  });

  // Runs
  r.add("POST", "/api/v1/runs", Role::kOperator, [&lab](RequestContext& c) {
    const json body = body_of(c);
    return ok(c, lab.start_run(body, c.caller), status::accepted);
  });
  r.add("GET", "/api/v1/runs", Role::kViewer,
        [&lab](RequestContext& c) {
          const auto spec = c.query.integer("spec_id", 1, std::numeric_limits<std::int64_t>::max());
          return ok(c, lab.views().runs(api::parse_pagination(c.query), spec, table_of(c)));
        },
        {"limit", "offset", "spec_id", "table"});
  r.add("GET", "/api/v1/runs/{id}", Role::kViewer,
        [&lab](RequestContext& c) { return ok(c, lab.views().run(id_of(c, "run"))); });
  r.add("GET", "/api/v1/runs/{id}/signals", Role::kViewer,
        [&lab](RequestContext& c) {
          const auto id = id_of(c, "run");
          const auto sq = api::parse_signal_query(c.query);
          const auto set = lab.views().run_signals(id, sq.names);
          if (sq.csv)
            return text_response(c.req, status::ok, api::signals_to_csv(set, sq.names, sq.decimate),
                                 "text/csv");
          return ok(c, api::signals_to_json(set, sq.names, sq.decimate));
        },
        {"names", "decimate", "format"});
  r.add("POST", "/api/v1/runs/{id}/abort", Role::kOperator, [&lab](RequestContext& c) {
    return ok(c, lab.abort_run(id_of(c, "run")), status::accepted);
  });
}

}  // namespace shakelab::server::http

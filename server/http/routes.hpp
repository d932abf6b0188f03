#pragma once
/// @file The REST routes of API v1 as one constexpr table: method, path template, minimum role,
/// the query parameters each takes, and its handler. register_routes() puts the table on the
/// router; tests/server checks every entry and its role against the OpenAPI document
/// (api/openapi.json), so the served routes and the contract cannot drift apart.
#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "server/http/router.hpp"
#include "storage/archive.hpp"

namespace shakelab::server {
class TokenAdmin;
}
namespace shakelab::server::lab {
class Lab;
}

namespace shakelab::server::http {

class RequestMetrics;

/// What the handlers reach.
struct RouteDeps {
  lab::Lab& lab;
  RequestMetrics& metrics;
  storage::Archive& archive;
  TokenAdmin& tokens;
};

using RouteHandler = Response (*)(RouteDeps&, RequestContext&);

struct RouteDef {
  std::string_view method;
  std::string_view path;
  Role min_role;
  RouteHandler handler;
  std::array<std::string_view, 4> query{};  ///< the only query parameters it takes ("" unused)
};

/// Every /api/v1 route and /metrics (tokens included, server/http/token_routes) but the
/// archive's own (server/export/archive_routes: tables, exports, run deletion) and the telemetry
/// WebSocket (an upgrade in the listener): a constexpr array in routes.cpp.
[[nodiscard]] std::span<const RouteDef> route_table();

/// Registers the archive's routes and every route of route_table() on the router.
void register_routes(Router& router, lab::Lab& lab, RequestMetrics& metrics,
                     std::size_t body_limit_bytes, storage::Archive& archive, TokenAdmin& tokens);

}  // namespace shakelab::server::http

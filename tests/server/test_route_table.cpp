// The route table and the OpenAPI document (api/openapi.json) agree: every served route is
// documented with the same minimum role and the same query parameters, and every documented
// operation is served (the telemetry WebSocket by the listener's upgrade, not the table).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "api/openapi.hpp"
#include "server/http/routes.hpp"

namespace shakelab::server::http {
namespace {

using nlohmann::json;

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

TEST(RouteTable, EveryRouteIsDocumentedWithItsRoleAndQuery) {
  const json& paths = api::openapi_document().at("paths");
  for (const RouteDef& r : route_table()) {
    const std::string method(r.method), path(r.path);
    SCOPED_TRACE(method + " " + path);
    ASSERT_NE(r.handler, nullptr);
    EXPECT_EQ(api::documented_role(method, path), role_name(r.min_role));
    ASSERT_TRUE(paths.contains(path) && paths.at(path).contains(lower(r.method)));
    std::set<std::string> served, documented;
    for (auto q : r.query)
      if (!q.empty()) served.emplace(q);
    for (const auto& p : paths.at(path).at(lower(r.method)).value("parameters", json::array()))
      if (p.at("in") == "query") documented.insert(p.at("name").get<std::string>());
    EXPECT_EQ(served, documented);
  }
}

TEST(RouteTable, EveryDocumentedOperationIsServed) {
  std::set<std::pair<std::string, std::string>> served;
  for (const RouteDef& r : route_table()) {
    EXPECT_TRUE(served.emplace(std::string(r.method), std::string(r.path)).second)
        << "twice: " << r.method << " " << r.path;
  }
  // Registered by server/export/archive_routes (the archive's own routes) next to the table.
  const std::set<std::pair<std::string, std::string>> archive_routes = {
      {"GET", "/api/v1/tables"},
      {"DELETE", "/api/v1/runs/{id}"},
      {"GET", "/api/v1/runs/{id}/export"},
      {"GET", "/api/v1/identifications/{id}/export"}};
  for (const auto& [method, path] : api::documented_routes()) {
    if (method == "GET" && path == "/api/v1/telemetry") continue;  // a WebSocket upgrade
    if (archive_routes.count({method, path})) continue;
    EXPECT_TRUE(served.count({method, path})) << method << " " << path << " is not served";
  }
}

TEST(RouteTable, RoleNamesAreTheDocumentsVocabulary) {
  EXPECT_STREQ(role_name(Role::kNone), "none");
  EXPECT_STREQ(role_name(Role::kViewer), "viewer");
  EXPECT_STREQ(role_name(Role::kOperator), "operator");
  EXPECT_STREQ(role_name(Role::kEngineer), "engineer");
}

}  // namespace
}  // namespace shakelab::server::http

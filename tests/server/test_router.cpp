// The route table answers 404, 405 (with Allow), 401 and 403 itself, in problem+json.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/problem.hpp"
#include "server/http/router.hpp"

namespace shakelab::server::http {
namespace {

Request make(bhttp::verb v, const std::string& target, const std::string& token = "") {
  Request r{v, target, 11};
  if (!token.empty()) r.set(bhttp::field::authorization, "Bearer " + token);
  return r;
}

Router table() {
  Router r;
  r.set_authenticator([](const std::string& t) {
    Caller c;
    if (t == "view") c.role = Role::kViewer;
    if (t == "op") c.role = Role::kOperator;
    c.name = t;
    return c;
  });
  r.add("GET", "/api/v1/things/{id}", Role::kViewer, [](RequestContext& c) {
    return json_response(c.req, bhttp::status::ok,
                         nlohmann::json{{"id", c.params.at("id")}}.dump());
  });
  r.add("POST", "/api/v1/things", Role::kOperator,
        [](RequestContext& c) { return json_response(c.req, bhttp::status::created, "{}"); });
  r.add("GET", "/api/v1/boom", Role::kNone,
        [](RequestContext&) -> Response { throw api::conflict("busy"); });
  return r;
}

nlohmann::json body(const Response& r) { return nlohmann::json::parse(r.body()); }

TEST(Router, MatchesPathParameters) {
  const auto r = table();
  const auto res = r.handle(make(bhttp::verb::get, "/api/v1/things/42?x=1", "view"), "127.0.0.1");
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_EQ(body(res)["id"], "42");
}

TEST(Router, NotFoundAndMethodNotAllowedAreProblems) {
  const auto r = table();
  auto res = r.handle(make(bhttp::verb::get, "/nope"), "");
  EXPECT_EQ(res.result_int(), 404u);
  EXPECT_EQ(res[bhttp::field::content_type], "application/problem+json");
  EXPECT_EQ(body(res)["status"], 404);
  res = r.handle(make(bhttp::verb::delete_, "/api/v1/things/1", "op"), "");
  EXPECT_EQ(res.result_int(), 405u);
  EXPECT_EQ(res[bhttp::field::allow], "GET");
}

TEST(Router, AuthenticationAndRoles) {
  const auto r = table();
  EXPECT_EQ(r.handle(make(bhttp::verb::get, "/api/v1/things/1"), "").result_int(), 401u);
  EXPECT_EQ(r.handle(make(bhttp::verb::get, "/api/v1/things/1", "bad"), "").result_int(), 401u);
  EXPECT_EQ(r.handle(make(bhttp::verb::post, "/api/v1/things", "view"), "").result_int(), 403u);
  EXPECT_EQ(r.handle(make(bhttp::verb::post, "/api/v1/things", "op"), "").result_int(), 201u);
  // The query form of the token (browsers' WebSockets cannot set headers).
  EXPECT_EQ(r.handle(make(bhttp::verb::get, "/api/v1/things/1?token=view"), "").result_int(), 200u);
}

TEST(Router, ApiErrorsBecomeTheirProblem) {
  const auto r = table();
  const auto res = r.handle(make(bhttp::verb::get, "/api/v1/boom"), "");
  EXPECT_EQ(res.result_int(), 409u);
  EXPECT_EQ(body(res)["detail"], "busy");
  EXPECT_EQ(body(res)["instance"], "/api/v1/boom");
}

}  // namespace
}  // namespace shakelab::server::http

// The route table answers 404, 405 (with Allow), 401 and 403 itself, in problem+json; parses
// the query strictly; and nothing a handler or the observer throws escapes handle().
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/problem.hpp"
#include "api/utf8.hpp"
#include "server/http/request_metrics.hpp"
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
  r.add("GET", "/api/v1/things", Role::kNone,
        [](RequestContext& c) {
          const auto limit = c.query.integer("limit", 1, 10).value_or(5);
          return json_response(c.req, bhttp::status::ok, nlohmann::json{{"limit", limit}}.dump());
        },
        {"limit"});
  r.add("POST", "/api/v1/things", Role::kOperator,
        [](RequestContext& c) { return json_response(c.req, bhttp::status::created, "{}"); });
  r.add("GET", "/api/v1/boom", Role::kNone,
        [](RequestContext&) -> Response { throw api::conflict("busy"); });
  return r;
}

nlohmann::json body(const Response& r) { return nlohmann::json::parse(r.body()); }

void expect_problem(const Response& res, unsigned status) {
  EXPECT_EQ(res.result_int(), status);
  EXPECT_EQ(res[bhttp::field::content_type], "application/problem+json");
  EXPECT_TRUE(api::is_valid_utf8(res.body())) << res.body();
  EXPECT_EQ(body(res)["status"], status);
}

TEST(Router, MatchesPathParameters) {
  const auto r = table();
  const auto res = r.handle(make(bhttp::verb::get, "/api/v1/things/42", "view"), "127.0.0.1");
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_EQ(body(res)["id"], "42");
}

TEST(Router, NotFoundAndMethodNotAllowedAreProblems) {
  const auto r = table();
  auto res = r.handle(make(bhttp::verb::get, "/nope"), "");
  expect_problem(res, 404);
  res = r.handle(make(bhttp::verb::delete_, "/api/v1/things/1", "op"), "");
  expect_problem(res, 405);
  EXPECT_EQ(res[bhttp::field::allow], "GET");
}

TEST(Router, PathsMustBeCanonical) {
  const auto r = table();
  // Empty segments, a trailing slash, an encoded slash and malformed escapes match nothing.
  for (const char* t : {"//api/v1/things", "/api//v1/things", "/api/v1/things/",
                        "/api/v1/things%2f1", "/api/v1%2fthings", "/api/v1/thing%", "/%zz", "/\xff",
                        "/api/v1/%c3%28", "/api/v1/things/1/%ff"}) {
    const auto res = r.handle(make(bhttp::verb::get, t, "view"), "");
    expect_problem(res, 404);
  }
  expect_problem(r.handle(make(bhttp::verb::get, "*"), ""), 400);
  expect_problem(r.handle(make(bhttp::verb::get, "http://h/api/v1/things"), ""), 400);
}

TEST(Router, AuthenticationAndRoles) {
  const auto r = table();
  EXPECT_EQ(r.handle(make(bhttp::verb::get, "/api/v1/things/1"), "").result_int(), 401u);
  EXPECT_EQ(r.handle(make(bhttp::verb::get, "/api/v1/things/1", "bad"), "").result_int(), 401u);
  EXPECT_EQ(r.handle(make(bhttp::verb::post, "/api/v1/things", "view"), "").result_int(), 403u);
  EXPECT_EQ(r.handle(make(bhttp::verb::post, "/api/v1/things", "op"), "").result_int(), 201u);
  // REST routes take the token in the Authorization header only (CONTRACT.md).
  EXPECT_EQ(r.handle(make(bhttp::verb::get, "/api/v1/things/1?token=view"), "").result_int(), 401u);
  // The scheme is case-insensitive (RFC 9110 11.1); two Authorization headers are refused.
  Request lower = make(bhttp::verb::get, "/api/v1/things/1");
  lower.set(bhttp::field::authorization, "bearer view");
  EXPECT_EQ(r.handle(lower, "").result_int(), 200u);
  Request twice = make(bhttp::verb::get, "/api/v1/things/1");
  twice.insert(bhttp::field::authorization, "Bearer view");
  twice.insert(bhttp::field::authorization, "Bearer op");
  EXPECT_EQ(r.handle(twice, "").result_int(), 401u);
}

TEST(Router, QueryIsStrictAndLimitedToTheRoutesParameters) {
  const auto r = table();
  EXPECT_EQ(body(r.handle(make(bhttp::verb::get, "/api/v1/things?limit=7"), ""))["limit"], 7);
  for (const char* t :
       {"/api/v1/things?limit=7&limit=8", "/api/v1/things?limit=1abc", "/api/v1/things?limit=%ff",
        "/api/v1/things?colour=red", "/api/v1/things?token=view"}) {
    const auto res = r.handle(make(bhttp::verb::get, t), "");
    expect_problem(res, 422);
    EXPECT_EQ(body(res)["errors"][0]["field"].get<std::string>().rfind("query.", 0), 0u) << t;
  }
  // A route without query parameters refuses any.
  expect_problem(r.handle(make(bhttp::verb::get, "/api/v1/things/1?x=1", "view"), ""), 422);
}

TEST(Router, ApiErrorsBecomeTheirProblem) {
  const auto r = table();
  const auto res = r.handle(make(bhttp::verb::get, "/api/v1/boom"), "");
  expect_problem(res, 409);
  EXPECT_EQ(body(res)["detail"], "busy");
  EXPECT_EQ(body(res)["instance"], "/api/v1/boom");
}

TEST(Router, WhateverAHandlerThrowsBecomesA500) {
  Router r;
  r.add("GET", "/int", Role::kNone, [](RequestContext&) -> Response { throw 42; });
  r.add("GET", "/std", Role::kNone,
        [](RequestContext&) -> Response { throw std::runtime_error("disk on fire \xff"); });
  r.add("GET", "/dump", Role::kNone, [](RequestContext& c) {
    // Serialising invalid UTF-8 is what took the process down (nlohmann type_error 316).
    return json_response(c.req, bhttp::status::ok, nlohmann::json{{"name", "\xff\xfe"}}.dump());
  });
  r.add("GET", "/bad-message", Role::kNone, [](RequestContext&) -> Response {
    throw api::validation("/name\xff", "bad value \xc3\x28 here");
  });
  for (const char* t : {"/int", "/std", "/dump"}) {
    const auto res = r.handle(make(bhttp::verb::get, t), "");
    expect_problem(res, 500);
  }
  const auto res = r.handle(make(bhttp::verb::get, "/bad-message"), "");
  expect_problem(res, 422);
}

TEST(Router, ObserverFailuresDoNotChangeTheAnswer) {
  Router r = table();
  int calls = 0;
  r.set_observer([&](const RequestContext&, const Response&) {
    ++calls;
    throw std::runtime_error("audit database is gone");
  });
  const auto res = r.handle(make(bhttp::verb::get, "/api/v1/things/3", "view"), "");
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_EQ(calls, 1);
}

TEST(Router, HeadDropsTheBody) {
  const auto r = table();
  const auto res = r.handle(make(bhttp::verb::head, "/api/v1/things/3", "view"), "");
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_TRUE(res.body().empty());
}

// Found by the http fuzz target: any token is a method to the HTTP parser, and each invented
// one added a series to /metrics for good (an unbounded table, fed without a token).
TEST(RequestMetrics, InventedMethodsShareOneSeries) {
  RequestMetrics m;
  for (int i = 0; i < 1000; ++i) {
    std::string method = "INVENTED";
    method += std::to_string(i);
    m.count(method, "(unmatched)", 404);
  }
  m.count("GET", "/api/v1/table", 200);
  const std::string text = m.text();
  EXPECT_NE(text.find("method=\"other\",route=\"(unmatched)\",status=\"404\"} 1000"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("method=\"GET\",route=\"/api/v1/table\",status=\"200\"} 1"),
            std::string::npos);
  EXPECT_EQ(text.find("INVENTED"), std::string::npos);
}

}  // namespace
}  // namespace shakelab::server::http

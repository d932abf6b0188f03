// The OpenAPI document (api/openapi.json, embedded): valid 3.1 shape, every route documented
// with responses, schemas' examples accepted by the parsers, and the schemas' required fields
// equal to what the parsers require (removing each required field is a 422 naming it; removing
// each optional one is not).
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "api/identification_request.hpp"
#include "api/openapi.hpp"
#include "api/run_request.hpp"
#include "api/spec.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

const json& schema(const std::string& name) {
  return openapi_document().at("components").at("schemas").at(name);
}

TEST(OpenApi, DocumentShape) {
  const json& doc = openapi_document();
  EXPECT_EQ(doc.at("openapi"), "3.1.0");
  EXPECT_TRUE(doc.at("info").contains("title"));
  EXPECT_EQ(doc.at("info").at("version"), SHAKELAB_VERSION);  // the project's, not the file's
  EXPECT_EQ(doc.at("components").at("securitySchemes").at("bearerAuth").at("scheme"), "bearer");
  // Serialises and parses back (what the server sends).
  EXPECT_EQ(json::parse(doc.dump()), doc);
}

TEST(OpenApi, EveryContractRouteIsDocumentedWithResponses) {
  const std::set<std::pair<std::string, std::string>> expected = {
      {"GET", "/api/v1/health"},
      {"GET", "/api/v1/openapi.json"},
      {"GET", "/metrics"},
      {"GET", "/api/v1/whoami"},
      {"GET", "/api/v1/table"},
      {"POST", "/api/v1/table/reset"},
      {"POST", "/api/v1/specs"},
      {"GET", "/api/v1/specs"},
      {"GET", "/api/v1/specs/{id}"},
      {"GET", "/api/v1/specs/{id}/prediction"},
      {"DELETE", "/api/v1/specs/{id}"},
      {"POST", "/api/v1/identifications"},
      {"GET", "/api/v1/identifications"},
      {"GET", "/api/v1/identifications/{id}"},
      {"GET", "/api/v1/identifications/{id}/frf"},
      {"POST", "/api/v1/identifications/{id}/approve"},
      {"POST", "/api/v1/identifications/{id}/abort"},
      {"POST", "/api/v1/runs"},
      {"GET", "/api/v1/runs"},
      {"GET", "/api/v1/runs/{id}"},
      {"GET", "/api/v1/runs/{id}/signals"},
      {"GET", "/api/v1/runs/{id}/report"},
      {"POST", "/api/v1/runs/{id}/abort"},
      {"DELETE", "/api/v1/runs/{id}"},
      {"GET", "/api/v1/runs/{id}/export"},
      {"GET", "/api/v1/identifications/{id}/export"},
      {"GET", "/api/v1/tables"},
      {"GET", "/api/v1/telemetry"},
      {"GET", "/api/v1/tokens"},
      {"GET", "/api/v1/tokens/{id}"},
      {"DELETE", "/api/v1/tokens/{id}"},
  };
  const auto routes = documented_routes();
  const std::set<std::pair<std::string, std::string>> got(routes.begin(), routes.end());
  EXPECT_EQ(got, expected);
  for (const auto& [method, path] : routes) {
    std::string m = method;
    for (auto& c : m) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const json& op = openapi_document().at("paths").at(path).at(m);
    SCOPED_TRACE(method + " " + path);
    ASSERT_FALSE(op.at("responses").empty());
    const bool open = path == "/api/v1/health" || path == "/api/v1/openapi.json";
    EXPECT_EQ(op.contains("security") && op.at("security").empty(), open);
    if (!open) {
      EXPECT_TRUE(op.contains("x-min-role"));
      EXPECT_TRUE(op.at("responses").contains("401"));
    }
    // Problem responses use problem+json.
    for (const auto& [status, r] : op.at("responses").items()) {
      if (status[0] == '4' || status[0] == '5') {
        EXPECT_TRUE(r.at("content").contains("application/problem+json")) << status;
      }
    }
    if (path.find("{id}") != std::string::npos) {
      EXPECT_EQ(op.at("parameters")[0].at("name"), "id");
    }
  }
  EXPECT_EQ(documented_role("POST", "/api/v1/identifications/{id}/approve"), "engineer");
  EXPECT_EQ(documented_role("GET", "/api/v1/health"), "none");
  EXPECT_EQ(documented_role("PUT", "/api/v1/health"), "");
}

TEST(OpenApi, AllRefsResolve) {
  std::function<void(const json&)> walk = [&](const json& j) {
    if (j.is_object()) {
      if (j.contains("$ref")) {
        const std::string r = j.at("$ref");
        ASSERT_EQ(r.rfind("#/components/schemas/", 0), 0u) << r;
        EXPECT_TRUE(openapi_document().at("components").at("schemas").contains(r.substr(21))) << r;
      }
      for (const auto& [_, v] : j.items()) walk(v);
    } else if (j.is_array()) {
      for (const auto& v : j) walk(v);
    }
  };
  walk(openapi_document());
}

using Parser = std::function<void(const json&)>;

/// For an object schema with an example: the example parses; removing a required property gives
/// 422 naming `prefix + /property`; removing an optional one still parses; an extra property is
/// refused (additionalProperties false).
void check_schema_against_parser(const std::string& name, const json& wrap_example,
                                 const std::string& prefix, const std::function<json(json)>& wrap,
                                 const Parser& parse) {
  SCOPED_TRACE(name);
  const json& s = schema(name);
  const json example = wrap_example.is_null() ? s.at("example") : wrap_example;
  ASSERT_NO_THROW(parse(wrap(example)));
  std::set<std::string> required;
  if (s.contains("required")) {
    for (const auto& r : s.at("required")) required.insert(r.get<std::string>());
  }
  // Fields required by a rule the schema states (x-conditionally-required, oneOf): the examples
  // are written so the rule applies, so removing them must fail too.
  if (s.contains("x-conditionally-required")) {
    for (const auto& r : s.at("x-conditionally-required")) required.insert(r.get<std::string>());
  }
  for (const auto& [prop, _] : s.at("properties").items()) {
    json reduced = example;
    if (!reduced.contains(prop)) continue;
    reduced.erase(prop);
    SCOPED_TRACE(prop);
    if (required.count(prop)) {
      EXPECT_API_ERROR(parse(wrap(reduced)), 422, prefix + "/" + prop);
    } else {
      EXPECT_NO_THROW(parse(wrap(reduced)));
    }
  }
  for (const auto& r : required) {
    EXPECT_TRUE(s.at("properties").contains(r)) << r;
  }
  if (s.contains("oneOf")) {
    for (const auto& alt : s.at("oneOf")) {
      for (const auto& r : alt.at("required")) {
        const auto& cond = s.at("x-conditionally-required");
        EXPECT_NE(std::find(cond.begin(), cond.end(), r), cond.end()) << r;
      }
    }
  }
  if (s.value("additionalProperties", true) == false) {
    json extra = example;
    extra["not_a_field"] = 1;
    EXPECT_API_ERROR(parse(wrap(extra)), 422, prefix + "/not_a_field");
  }
}

TEST(OpenApi, SpecSchemasMatchParseSpec) {
  const SpecLimits limits;
  const Parser parse = [&](const json& b) { (void)parse_spec(b, limits); };
  const json base = schema("Spec").at("example");
  auto at = [&](const char* key) {
    return [base, key](json part) {
      json b = base;
      b[key] = std::move(part);
      return b;
    };
  };
  check_schema_against_parser(
      "Spec", nullptr, "", [](json b) { return b; }, parse);
  for (const char* r :
       {"RandomReference", "SineSweepReference", "RecordSamplesReference", "RecordAt2Reference"}) {
    check_schema_against_parser(r, nullptr, "/reference", at("reference"), parse);
  }
  for (const char* c : {"FlTvcController", "FlController", "ClassicalController"}) {
    check_schema_against_parser(c, nullptr, "/controller", at("controller"), parse);
  }
  // open_loop's example makes the reference optional: check it on a body without one.
  json no_ref = base;
  no_ref.erase("reference");
  check_schema_against_parser(
      "OpenLoopController", nullptr, "/controller",
      [no_ref](json part) {
        json b = no_ref;
        b["controller"] = std::move(part);
        return b;
      },
      parse);
}

TEST(OpenApi, RequestSchemasMatchTheirParsers) {
  check_schema_against_parser(
      "IdentificationRequest", nullptr, "", [](json b) { return b; },
      [](const json& b) { (void)parse_identification_request(b, {}); });
  check_schema_against_parser(
      "RunRequest", nullptr, "", [](json b) { return b; },
      [](const json& b) { (void)parse_run_request(b); });
  EXPECT_EQ(schema("RunRequest").at("required"), json({"spec_id"}));
  EXPECT_FALSE(schema("IdentificationRequest").contains("required"));
}

TEST(OpenApi, BoundsInSchemaMatchParser) {
  // A few stated bounds, checked against the parser at and beyond the edge.
  const auto& ident = schema("IdentificationRequest").at("properties");
  EXPECT_EQ(ident.at("blocks").at("maximum"), 64);
  EXPECT_NO_THROW((void)parse_identification_request({{"blocks", 64}}, {}));
  EXPECT_API_ERROR(parse_identification_request({{"blocks", 65}}, {}), 422, "/blocks");
  const auto& spec = schema("Spec").at("properties");
  EXPECT_EQ(spec.at("level_db").at("minimum"), -40);
  EXPECT_EQ(spec.at("level_db").at("maximum"), 12);
  const auto& classical = schema("ClassicalController").at("properties");
  EXPECT_EQ(classical.at("iterations").at("maximum"), 20);
  EXPECT_EQ(classical.at("gain").at("exclusiveMaximum"), 2);  // 2 diverges
}

}  // namespace
}  // namespace shakelab::api

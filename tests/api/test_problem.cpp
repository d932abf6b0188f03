// Problem JSON shape (RFC 7807) and the status/type of every factory.
#include <gtest/gtest.h>

#include "api/problem.hpp"

namespace shakelab::api {
namespace {

TEST(Problem, ValidationJsonHasRfc7807MembersAndFieldErrors) {
  ApiError e = validation("/reference/band_hz/1", "band above Nyquist");
  e.problem().instance = "/api/v1/specs";
  const auto j = to_json(e.problem());
  EXPECT_EQ(j.at("type"), "https://shakelab.dev/problems/validation");
  EXPECT_EQ(j.at("status"), 422);
  EXPECT_EQ(j.at("title"), "Invalid request");
  EXPECT_EQ(j.at("detail"), "band above Nyquist");
  EXPECT_EQ(j.at("instance"), "/api/v1/specs");
  ASSERT_EQ(j.at("errors").size(), 1u);
  EXPECT_EQ(j.at("errors")[0].at("field"), "/reference/band_hz/1");
  EXPECT_EQ(j.at("errors")[0].at("message"), "band above Nyquist");
}

TEST(Problem, OmitsEmptyInstanceAndErrors) {
  const auto j = to_json(not_found("run 7 does not exist").problem());
  EXPECT_FALSE(j.contains("instance"));
  EXPECT_FALSE(j.contains("errors"));
  EXPECT_EQ(j.size(), 4u);
}

TEST(Problem, FactoriesCarryContractStatusAndSlug) {
  struct Case {
    ApiError error;
    int status;
    const char* slug;
  };
  const Case cases[] = {
      {bad_request("x"), 400, "bad-request"},
      {malformed_json("x", 3), 400, "malformed-json"},
      {unauthorized(), 401, "unauthorized"},
      {forbidden("x"), 403, "forbidden"},
      {not_found("x"), 404, "not-found"},
      {method_not_allowed("x", "GET"), 405, "method-not-allowed"},
      {conflict("x"), 409, "conflict"},
      {payload_too_large(10), 413, "payload-too-large"},
      {unsupported_media_type("text/plain"), 415, "unsupported-media-type"},
      {validation("/a", "x"), 422, "validation"},
      {internal(), 500, "internal"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(c.error.status(), c.status);
    EXPECT_EQ(c.error.problem().type, std::string(kProblemTypeBase) + c.slug);
    EXPECT_EQ(to_json(c.error.problem()).at("status"), c.status);
  }
}

TEST(Problem, MethodNotAllowedCarriesAllow) {
  const ApiError e = method_not_allowed("PUT not allowed", "GET, DELETE");
  EXPECT_EQ(e.problem().allow, "GET, DELETE");
  EXPECT_EQ(to_json(e.problem()).at("allow"), "GET, DELETE");
}

TEST(Problem, MessagesNameTheNumbers) {
  EXPECT_NE(payload_too_large(33554432).problem().detail.find("33554432"), std::string::npos);
  EXPECT_NE(malformed_json("syntax error", 17).problem().detail.find("byte 17"), std::string::npos);
  const ApiError multi = validation({{"/a", "first"}, {"/b", "second"}});
  EXPECT_EQ(to_json(multi.problem()).at("errors").size(), 2u);
  EXPECT_NE(multi.problem().detail.find("first"), std::string::npos);
}

}  // namespace
}  // namespace shakelab::api

// Strict JSON readers: parse errors with byte positions, field pointers in every error.
#include <gtest/gtest.h>

#include "api/json_body.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

TEST(JsonBody, MalformedBodyIs400WithBytePosition) {
  auto err = testing::api_error_of([] { (void)parse_body(R"({"a": 1,, })"); });
  ASSERT_TRUE(err);
  EXPECT_EQ(err->status(), 400);
  EXPECT_EQ(err->problem().type, "https://shakelab.dev/problems/malformed-json");
  // The second comma is byte 8 (0-based).
  EXPECT_NE(err->problem().detail.find("byte 8"), std::string::npos) << err->what();
}

TEST(JsonBody, EmptyBodyIsNull) {
  EXPECT_TRUE(parse_body("").is_null());
  EXPECT_TRUE(parse_body("  \n").is_null());
}

TEST(JsonBody, BareNanIsMalformedAndNamesTheField) {
  auto err = testing::api_error_of(
      [] { (void)parse_body(R"({"s": "NaN inside a string", "x": [1, NaN, -Infinity]})"); });
  ASSERT_TRUE(err);
  EXPECT_EQ(err->status(), 400);
  EXPECT_EQ(err->problem().type, "https://shakelab.dev/problems/malformed-json");
  ASSERT_FALSE(err->problem().errors.empty());
  EXPECT_EQ(err->problem().errors[0].field, "/x/1");
  EXPECT_API_ERROR(parse_body(R"({"name": NaN})"), 400, "/name");
  EXPECT_API_ERROR(parse_body(R"({"a": {"b": Infinity}})"), 400, "/a/b");
  EXPECT_API_ERROR(parse_body("NaN"), 400, "/");
  // Quoted, it is a string like any other; a number field then refuses it by type.
  const json j = parse_body(R"({"s": "NaN", "x": ["NaN"]})");
  EXPECT_EQ(j.at("s"), "NaN");
  EXPECT_API_ERROR(require<std::vector<double>>(j, "/x"), 422, "/x/0");
}

TEST(JsonBody, NumbersBeyondADoubleAre422NamingTheField) {
  EXPECT_API_ERROR(parse_body(R"({"blocks": 1e999})"), 422, "/blocks");
  EXPECT_API_ERROR(parse_body(R"({"r": {"band_hz": [1, -1e400]}})"), 422, "/r/band_hz/1");
  EXPECT_API_ERROR(parse_body("1e999999"), 422, "/");
  // Huge but finite integers and doubles parse; the field validators judge them.
  EXPECT_EQ(parse_body(R"({"a": 1e308})").at("a"), 1e308);
  EXPECT_TRUE(parse_body(R"({"a": 123456789012345678901234567890})").at("a").is_number_float());
}

TEST(JsonBody, InvalidUtf8DuplicateKeysAndDepthNameTheField) {
  EXPECT_API_ERROR(parse_body("{\"name\": \"\xff\xfe\"}"), 400, "/name");
  EXPECT_API_ERROR(parse_body("{\"a\": [\"ok\", \"\xc3\x28\"]}"), 400, "/a/1");
  EXPECT_API_ERROR(parse_body("{\"a\": {\"\xff\": 1}}"), 400, "/a");
  EXPECT_API_ERROR(parse_body(R"({"s": "\ud800"})"), 400, "/s");  // a lone surrogate escape
  EXPECT_API_ERROR(parse_body(R"({"name": "a", "name": "b"})"), 422, "/name");
  for (std::size_t depth : {65u, 100000u}) {  // refused at level 65, never a deep DOM
    auto err = testing::api_error_of([&] { (void)parse_body(std::string(depth, '[')); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->status(), 400);
    EXPECT_NE(err->problem().detail.find("nesting deeper than 64"), std::string::npos);
  }
  EXPECT_NO_THROW((void)parse_body(std::string(64, '[') + std::string(64, ']')));
}

TEST(JsonBody, RequireNamesMissingField) {
  const json j = json::parse(R"({"reference": {"kind": "random"}})");
  EXPECT_API_ERROR(require<double>(j, "/reference/duration_s"), 422, "/reference/duration_s");
  auto err = testing::api_error_of([&] { (void)require<double>(j, "/reference/duration_s"); });
  EXPECT_NE(std::string(err->what()).find("is required"), std::string::npos);
}

TEST(JsonBody, WrongTypeSaysExpectedNumber) {
  const json j = json::parse(R"({"d": "20"})");
  auto err = testing::api_error_of([&] { (void)require<double>(j, "/d"); });
  ASSERT_TRUE(err);
  EXPECT_EQ(err->status(), 422);
  EXPECT_NE(err->problem().detail.find("expected number, got string"), std::string::npos);
}

TEST(JsonBody, ParentNotAnObjectIsNamed) {
  const json j = json::parse(R"({"reference": 3})");
  EXPECT_API_ERROR(require<double>(j, "/reference/duration_s"), 422, "/reference");
}

TEST(JsonBody, IntegersAreStrict) {
  const json j = json::parse(R"({"a": 16.0, "b": 16.5, "c": -1, "d": 1e30})");
  EXPECT_EQ(require<int>(j, "/a"), 16);
  EXPECT_API_ERROR(require<int>(j, "/b"), 422, "/b");
  EXPECT_API_ERROR(require<std::uint64_t>(j, "/c"), 422, "/c");
  EXPECT_API_ERROR(require<int>(j, "/d"), 422, "/d");
}

TEST(JsonBody, OptionalTreatsNullAsAbsent) {
  const json j = json::parse(R"({"a": null, "b": 2})");
  EXPECT_FALSE(optional<double>(j, "/a").has_value());
  EXPECT_FALSE(optional<double>(j, "/missing").has_value());
  EXPECT_EQ(value_or<double>(j, "/b", 5.0), 2.0);
  EXPECT_EQ(value_or<double>(j, "/a", 5.0), 5.0);
}

TEST(JsonBody, UnknownKeyIsNamed) {
  const json j = json::parse(R"({"controller": {"kind": "fl", "kp": 3}})");
  EXPECT_API_ERROR(reject_unknown_keys(j, "/controller", {"kind", "variant"}), 422,
                   "/controller/kp");
  EXPECT_NO_THROW(reject_unknown_keys(j, "", {"controller"}));
}

TEST(JsonBody, OneOfListsChoices) {
  const json j = json::parse(R"({"estimator": "h3"})");
  auto err = testing::api_error_of([&] { (void)one_of(j, "/estimator", {"h1", "h2"}, "h1"); });
  ASSERT_TRUE(err);
  EXPECT_EQ(err->problem().errors.at(0).field, "/estimator");
  EXPECT_NE(err->problem().detail.find("h1, h2"), std::string::npos);
  EXPECT_EQ(one_of(json::object(), "/estimator", {"h1", "h2"}, "h2"), "h2");
}

TEST(JsonBody, PointerEscaping) {
  EXPECT_EQ(join_pointer("/a", "b/c~d"), "/a/b~1c~0d");
  const json j = json::parse(R"({"b/c~d": 4})");
  EXPECT_EQ(require<int>(j, join_pointer("", "b/c~d")), 4);
  EXPECT_EQ(fmt_num(6000.0), "6000");
  EXPECT_EQ(fmt_num(0.02), "0.02");
}

}  // namespace
}  // namespace shakelab::api

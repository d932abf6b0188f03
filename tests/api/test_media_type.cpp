// Content-Type per RFC 9110 8.3.1: case-insensitive type, parameters, +json suffixes.
#include <gtest/gtest.h>

#include "api/media_type.hpp"

namespace shakelab::api {
namespace {

TEST(MediaType, ParsesTypeSubtypeAndParameters) {
  const auto m = parse_media_type("Application/JSON ; Charset=\"UTF-8\"; q=1");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->type, "application");
  EXPECT_EQ(m->subtype, "json");
  ASSERT_EQ(m->parameters.size(), 2u);
  EXPECT_EQ(m->parameters[0].first, "charset");
  EXPECT_EQ(m->parameters[0].second, "UTF-8");
}

TEST(MediaType, JsonOnly) {
  for (const char* ok : {"application/json", "APPLICATION/JSON", "application/json; charset=utf-8",
                         "application/json;charset=UTF-8", "application/problem+json",
                         "application/vnd.shakelab.spec+json", "application/json;"}) {
    EXPECT_TRUE(is_json_media_type(ok)) << ok;
  }
  for (const char* bad :
       {"text/notjson", "text/json", "application/x-www-form-urlencoded", "application/jsonx",
        "application/+json", "json", "application/", "/json", "application/json; charset=latin1",
        "application /json", "application/json; charset", "application/json; =x",
        "application/json; a=\"unterminated", "\xff", "", "application/json, text/plain",
        "multipart/form-data; boundary=json"}) {
    EXPECT_FALSE(is_json_media_type(bad)) << bad;
  }
}

}  // namespace
}  // namespace shakelab::api

// The one strict query parser: digits only, in range, each parameter once, known names only,
// valid UTF-8 without control characters; errors name query.<name>.
#include <gtest/gtest.h>

#include "api/query.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

TEST(Query, DecodesPairsInOrder) {
  const auto q = Query::parse("names=aref%2Ca&format=csv&x=a+b&&empty");
  ASSERT_EQ(q.items().size(), 4u);
  EXPECT_EQ(q.items()[0].second, "aref,a");
  EXPECT_EQ(q.items()[2].second, "a b");
  EXPECT_EQ(q.items()[3].first, "empty");
  EXPECT_TRUE(Query::parse("").items().empty());
}

TEST(Query, MalformedEscapesAndBadBytesNameTheParameter) {
  EXPECT_API_ERROR(Query::parse("limit=%ff"), 422, "query.limit");     // invalid UTF-8
  EXPECT_API_ERROR(Query::parse("limit=%c3%28"), 422, "query.limit");  // invalid UTF-8
  EXPECT_API_ERROR(Query::parse("limit=%zz"), 422, "query.limit");
  EXPECT_API_ERROR(Query::parse("limit=%4"), 422, "query.limit");
  EXPECT_API_ERROR(Query::parse("limit=1%00"), 422, "query.limit");
  EXPECT_API_ERROR(Query::parse("limit=%0a1"), 422, "query.limit");
  EXPECT_API_ERROR(Query::parse("%ff=1"), 422, "query");
  EXPECT_API_ERROR(Query::parse("=1"), 422, "query");
  // Valid UTF-8 is fine as a value (it is then refused, or not, by the parameter's rule).
  EXPECT_EQ(Query::parse("format=%C3%A9").get("format"), "\xC3\xA9");
}

TEST(Query, IntegersAreDigitsOnlyAndInRange) {
  auto q = [](const char* raw) { return Query::parse(raw).integer("limit", 1, 500); };
  EXPECT_EQ(q("limit=20"), 20);
  EXPECT_EQ(q("limit=007"), 7);
  EXPECT_FALSE(q("other=1").has_value());
  for (const char* bad : {"limit=0", "limit=501", "limit=-1", "limit=+5", "limit=5x", "limit=1abc",
                          "limit=1.0", "limit=1e2", "limit=0x10", "limit=+", "limit=%205",
                          "limit=5%20", "limit=", "limit", "limit=99999999999999999999999999999"}) {
    SCOPED_TRACE(bad);
    EXPECT_API_ERROR(q(bad), 422, "query.limit");
  }
}

TEST(Query, RepeatedParametersAreRefused) {
  EXPECT_API_ERROR(Query::parse("limit=1&limit=2").get("limit"), 422, "query.limit");
  EXPECT_API_ERROR(Query::parse("limit=1&limit=1").integer("limit", 1, 9), 422, "query.limit");
}

TEST(Query, UnknownParametersAreRefusedAndTokenIsExplained) {
  const auto q = Query::parse("limit=1&colour=blue");
  EXPECT_API_ERROR(q.allow_only({"limit", "offset"}), 422, "query.colour");
  EXPECT_NO_THROW(Query::parse("limit=1").allow_only({"limit"}));
  auto err = testing::api_error_of([] { Query::parse("token=abc").allow_only({}); });
  ASSERT_TRUE(err);
  EXPECT_NE(err->problem().detail.find("Authorization header"), std::string::npos);
}

TEST(Query, DecimalNumbers) {
  auto n = [](const char* raw) { return Query::parse(raw).number("rate_hz", 0.0, 1000.0); };
  EXPECT_DOUBLE_EQ(*n("rate_hz=500"), 500.0);
  EXPECT_DOUBLE_EQ(*n("rate_hz=12.5"), 12.5);
  for (const char* bad :
       {"rate_hz=0", "rate_hz=1001", "rate_hz=1e3", "rate_hz=inf", "rate_hz=nan", "rate_hz=-1",
        "rate_hz=.5", "rate_hz=5.", "rate_hz=1.2.3", "rate_hz=%ff", "rate_hz=0x10"}) {
    SCOPED_TRACE(bad);
    EXPECT_API_ERROR(n(bad), 422, "query.rate_hz");
  }
}

TEST(Query, SignalNamesUniqueAndKnown) {
  const auto all = parse_signal_query(Query::parse(""));
  EXPECT_EQ(all.names, run_signal_names());
  EXPECT_EQ(all.decimate, 1);
  EXPECT_FALSE(all.csv);
  const auto q = parse_signal_query(Query::parse("names=aref,a,t&decimate=10&format=csv"));
  EXPECT_EQ(q.names, (std::vector<std::string>{"aref", "a", "t"}));
  EXPECT_EQ(q.decimate, 10);
  EXPECT_TRUE(q.csv);
  for (const char* bad : {"names=aref,pressure", "names=a,a", "names=a,,x", "names=a,", "names=,a",
                          "names=", "names=A", "names=a&names=x"}) {
    SCOPED_TRACE(bad);
    EXPECT_API_ERROR(parse_signal_query(Query::parse(bad)), 422, "query.names");
  }
  EXPECT_API_ERROR(parse_signal_query(Query::parse("decimate=0")), 422, "query.decimate");
  EXPECT_API_ERROR(parse_signal_query(Query::parse("decimate=2x")), 422, "query.decimate");
  EXPECT_API_ERROR(parse_signal_query(Query::parse("decimate=%ff")), 422, "query.decimate");
  EXPECT_API_ERROR(parse_signal_query(Query::parse("format=xml")), 422, "query.format");
  EXPECT_API_ERROR(parse_signal_query(Query::parse("format=CSV")), 422, "query.format");
}

TEST(Query, PaginationAndIds) {
  const auto p = parse_pagination(Query::parse("limit=20&offset=40"));
  EXPECT_EQ(p.limit, 20);
  EXPECT_EQ(p.offset, 40);
  EXPECT_EQ(parse_pagination(Query::parse("")).limit, 50);
  EXPECT_API_ERROR(parse_pagination(Query::parse("limit=0")), 422, "query.limit");
  EXPECT_API_ERROR(parse_pagination(Query::parse("limit=501")), 422, "query.limit");
  EXPECT_API_ERROR(parse_pagination(Query::parse("offset=-1")), 422, "query.offset");
  EXPECT_API_ERROR(parse_pagination(Query::parse("offset=9007199254740993")), 422, "query.offset");
  EXPECT_EQ(parse_id("17", "run"), 17);
  EXPECT_EQ(parse_id("9223372036854775807", "run"), 9223372036854775807LL);
  for (const char* bad : {"abc", "0", "-1", "+1", " 1", "1 ", "1abc", "0x1", "1e3", "",
                          "99999999999999999999", "9223372036854775808", "\xff"}) {
    SCOPED_TRACE(bad);
    EXPECT_API_ERROR(parse_id(bad, "run"), 404, "");
  }
}

}  // namespace
}  // namespace shakelab::api

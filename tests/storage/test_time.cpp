// RFC 3339 timestamps: UTC, millisecond precision, 'Z' suffix.

#include <gtest/gtest.h>

#include <chrono>
#include <regex>

#include "storage/time.hpp"

namespace shakelab::storage {
namespace {

TEST(Time, FormatsKnownInstant) {
  using namespace std::chrono;
  // 2020-05-01T12:34:56.789Z = 1588336496.789 s after the epoch.
  const system_clock::time_point t{milliseconds{1588336496789}};
  EXPECT_EQ(to_rfc3339(t), "2020-05-01T12:34:56.789Z");
  EXPECT_EQ(to_rfc3339(system_clock::time_point{}), "1970-01-01T00:00:00.000Z");
}

TEST(Time, NowHasRfc3339Shape) {
  EXPECT_TRUE(std::regex_match(now_rfc3339(),
                               std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d{3}Z)")));
}

}  // namespace
}  // namespace shakelab::storage

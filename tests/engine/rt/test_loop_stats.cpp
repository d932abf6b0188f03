#include "engine/rt/loop_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace shakelab::rt {
namespace {

// One bucket's relative width: the histogram's stated accuracy.
const double kBucketRatio = std::pow(10.0, 1.0 / LatencyHistogram::kBucketsPerDecade);

void expect_within_bucket(double got, double want) {
  EXPECT_GT(got, want / kBucketRatio) << "want " << want;
  EXPECT_LT(got, want * kBucketRatio) << "want " << want;
}

TEST(LatencyHistogram, EmptyGivesZeros) {
  LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile(0.5), 0.0);
  EXPECT_EQ(h.summary().max_s, 0.0);
}

TEST(LatencyHistogram, PercentilesOfAUniformRamp) {
  // 1..10000 us: the q-quantile by nearest rank is q*10000 us.
  LatencyHistogram h;
  for (int i = 1; i <= 10000; ++i) h.record(i * 1e-6);
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.count, 10000u);
  expect_within_bucket(s.p50_s, 5000e-6);
  expect_within_bucket(s.p99_s, 9900e-6);
  expect_within_bucket(s.p999_s, 9990e-6);
  EXPECT_DOUBLE_EQ(s.max_s, 10000e-6);
  EXPECT_LE(s.p999_s, s.max_s);
}

TEST(LatencyHistogram, RareOutliersShowOnlyInTheHighPercentiles) {
  // 9985 cycles of 2 us, 15 of 3 ms: p50 and p99 see 2 us, p99.9 sees the outliers.
  LatencyHistogram h;
  for (int i = 0; i < 9985; ++i) h.record(2e-6);
  for (int i = 0; i < 15; ++i) h.record(3e-3);
  expect_within_bucket(h.percentile(0.5), 2e-6);
  expect_within_bucket(h.percentile(0.99), 2e-6);
  expect_within_bucket(h.percentile(0.999), 3e-3);
  EXPECT_DOUBLE_EQ(h.summary().max_s, 3e-3);
}

TEST(LatencyHistogram, OutOfRangeValuesAreKept) {
  LatencyHistogram h;
  h.record(0.0);
  h.record(-1.0);   // clock glitch: counted as 0
  h.record(100.0);  // beyond the last decade: overflow bucket
  EXPECT_EQ(h.count(), 3u);
  EXPECT_DOUBLE_EQ(h.summary().max_s, 100.0);
  EXPECT_DOUBLE_EQ(h.percentile(1.0), 100.0);
}

TEST(LoopStats, CountsOverrunsAndTheLongestBurst) {
  LoopStats st;
  // Pattern: 2 overruns, 1 ok, 4 overruns, 3 ok, 1 overrun.
  const bool pattern[] = {true, true, false, true, true, true, true, false, false, false, true};
  for (bool o : pattern) st.record_cycle(1e-6, 5e-6, o);
  st.record_cycle(1e-6, -1.0, false);  // a fast-paced cycle has no lateness
  const LoopStatsSnapshot s = st.snapshot();
  EXPECT_EQ(s.cycles, 12u);
  EXPECT_EQ(s.paced_cycles, 11u);
  EXPECT_EQ(s.overruns, 7u);
  EXPECT_EQ(s.longest_overrun_burst, 4u);
  EXPECT_EQ(s.compute.count, 12u);
  EXPECT_EQ(s.lateness.count, 11u);
}

}  // namespace
}  // namespace shakelab::rt

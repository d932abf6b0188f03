// What a job records: the signal set by kind, and dp from the measured pressures.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::kPi;
using testing::ToyPlant;
constexpr double kDt = ToyPlant::kDt;

std::unique_ptr<Job> sine(JobKind kind) {
  auto job = testing::make_job(
      1, 3000,
      [](double t) {
        control::Setpoint s;
        s.u_ff_v = 0.3 * std::sin(2 * kPi * 5.0 * t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->kind = kind;
  job->prepare(kDt, ToyPlant::kEndStop);
  return job;
}

TEST(Recording, RunKeepsReferenceErrorAndDpFromMeasuredPressures) {
  auto job = sine(JobKind::kRun);
  ToyPlant plant;
  ASSERT_EQ(run_blocking(plant, *job, LoopConfig{}), JobStatus::kCompleted);
  const Recording& r = job->recording;
  ASSERT_EQ(r.samples, 3000u);
  EXPECT_EQ(r.dp.size(), 3000u);
  EXPECT_TRUE(r.p1.empty());
  // Re-run to get the pressures the run saw (the toy plant is deterministic).
  ToyPlant again;
  double last = 0.0, worst = 0.0, peak = 0.0;
  for (std::size_t i = 0; i < 3000; ++i) {
    const io::Measurements m = again.read();
    const double dpress = m.p1_pa - m.p2_pa;
    if (i > 0) {
      const double want = job->piston_area_m2 * (dpress - last) / kDt;
      worst = std::max(worst, std::abs(r.dp[i] - want));
      peak = std::max(peak, std::abs(want));
    }
    last = dpress;
    again.write(r.u[i]);
    again.advance();
  }
  EXPECT_EQ(r.dp[0], 0.0);
  EXPECT_GT(peak, 1e3);
  EXPECT_LE(worst, 1e-9 * peak);
}

TEST(Recording, IdentificationKeepsPressuresAndLoadCellNotTheReference) {
  auto job = sine(JobKind::kIdentification);
  ToyPlant plant;
  ASSERT_EQ(run_blocking(plant, *job, LoopConfig{}), JobStatus::kCompleted);
  const Recording& r = job->recording;
  ASSERT_EQ(r.samples, 3000u);
  for (const auto* v : {&r.t, &r.a, &r.x, &r.ysp, &r.u, &r.p1, &r.p2, &r.load_cell}) {
    EXPECT_EQ(v->size(), 3000u);
  }
  EXPECT_TRUE(r.aref.empty());
  EXPECT_TRUE(r.err.empty());
  EXPECT_TRUE(r.dp.empty());
  EXPECT_NEAR(r.p1[100] + r.p2[100], ToyPlant::kPs, 1.0) << "toy chambers are symmetric";
  EXPECT_NE(r.p1[1000], r.p1[0]);
}

}  // namespace
}  // namespace shakelab::rt

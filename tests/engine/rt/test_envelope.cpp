// Fade-in / fade-out envelope and level scaling, on the Job and through a whole run.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "engine/rt/job.hpp"
#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::kPi;
using testing::ToyPlant;
constexpr double kDt = ToyPlant::kDt;

TEST(LevelScale, DecibelsToAmplitude) {
  EXPECT_DOUBLE_EQ(level_db_to_scale(0.0), 1.0);
  EXPECT_NEAR(level_db_to_scale(-6.0), 0.501187, 1e-6);
  EXPECT_NEAR(level_db_to_scale(20.0), 10.0, 1e-12);
  EXPECT_THROW((void)level_db_to_scale(std::nan("")), std::invalid_argument);
}

TEST(Envelope, CosineTapersAtBothEndsAndScaleInBetween) {
  Job j;
  j.setpoints.resize(10001);  // 1 s
  j.level_scale = 0.5;
  j.fade_in_s = 0.2;
  j.fade_out_s = 0.1;
  const std::size_t last = j.setpoints.size() - 1;
  EXPECT_DOUBLE_EQ(j.envelope(0, kDt), 0.0);
  EXPECT_DOUBLE_EQ(j.envelope(last, kDt), 0.0);
  // Half-way up the fade-in the taper is 1/2; a quarter of the way, (1 - cos(pi/4))/2.
  EXPECT_NEAR(j.envelope(1000, kDt), 0.5 * 0.5, 1e-12);
  EXPECT_NEAR(j.envelope(500, kDt), 0.5 * 0.5 * (1 - std::cos(kPi / 4)), 1e-12);
  EXPECT_NEAR(j.envelope(2000, kDt), 0.5, 1e-12);
  EXPECT_NEAR(j.envelope(5000, kDt), 0.5, 1e-12);
  EXPECT_NEAR(j.envelope(last - 500, kDt), 0.5 * 0.5, 1e-12);
  // Monotone up through the fade-in, down through the fade-out.
  for (std::size_t n = 1; n <= 2000; ++n) ASSERT_GE(j.envelope(n, kDt), j.envelope(n - 1, kDt));
  for (std::size_t n = last - 1000; n < last; ++n) {
    ASSERT_GE(j.envelope(n, kDt), j.envelope(n + 1, kDt));
  }
  EXPECT_EQ(j.envelope(last + 1, kDt), 0.0) << "outside the sequence";
}

TEST(Envelope, FadesLongerThanTheJobAreRefused) {
  auto j = testing::make_job(
      1, 1000, [](double) { return control::Setpoint{}; },
      std::make_unique<testing::FeedForwardOnly>());
  j->fade_in_s = 0.06;
  j->fade_out_s = 0.05;  // 0.11 s > 0.1 s
  EXPECT_THROW(j->prepare(kDt, ToyPlant::kEndStop), std::invalid_argument);
  j->fade_out_s = 0.04;
  EXPECT_NO_THROW(j->prepare(kDt, ToyPlant::kEndStop));
}

// Through a run: the recorded reference and the command are the setpoint times scale times
// envelope, sample for sample.
TEST(Envelope, AppliedToTheWholeSetpointInARun) {
  const double f = 5.0;
  auto job = testing::make_job(
      7, 5000,
      [&](double t) {
        control::Setpoint s;
        s.a_ref_m_s2 = 3.0 * std::sin(2 * kPi * f * t);
        s.u_ff_v = 0.2 * std::sin(2 * kPi * f * t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->level_scale = level_db_to_scale(-6.0);
  job->fade_in_s = 0.1;
  job->fade_out_s = 0.1;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  LoopConfig cfg;
  ASSERT_EQ(run_blocking(plant, *job, cfg), JobStatus::kCompleted);
  const Recording& r = job->recording;
  ASSERT_EQ(r.samples, 5000u);
  ASSERT_EQ(r.aref.size(), 5000u) << "trimmed";
  for (std::size_t n = 0; n < 5000; ++n) {
    const double w = job->envelope(n, kDt);
    ASSERT_NEAR(r.aref[n], job->setpoints[n].a_ref_m_s2 * w, 1e-12) << n;
    ASSERT_NEAR(r.u[n], job->setpoints[n].u_ff_v * w, 1e-12) << n;
    ASSERT_NEAR(r.t[n], n * kDt, 1e-9);
  }
  EXPECT_NEAR(r.aref[2500 - 50], 3.0 * 0.501187 * std::sin(2 * kPi * f * 0.245), 1e-5);
  EXPECT_EQ(job->samples_executed, 5000u);
}

// The cycle looks the abort fade's gains up (Job::fade_table) instead of taking a cosine per
// block of the reference's excursion: the same bits, and the cosine for any other length.
TEST(FadeTable, TheCosineTaperBitForBit) {
  auto job = testing::make_job(
      3, 20000,
      [](double t) {
        return control::Setpoint{0, 0.01 * std::sin(t), 0, 0, 0};
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->limits.abort_fade_s = 0.5;
  job->prepare(kDt, ToyPlant::kEndStop);
  const std::size_t fade = cycles_of(0.5, kDt);
  ASSERT_EQ(fade, 5000u);
  ASSERT_EQ(job->fade_table.size(), fade);
  for (std::size_t k = 0; k < fade + 3; ++k) {
    ASSERT_EQ(job->fade_gain(k, fade), taper_down(k, fade)) << k;
    ASSERT_EQ(job->fade_gain(k, 77), taper_down(k, 77)) << k;
  }
  EXPECT_EQ(job->fade_gain(0, fade), 1.0);
  EXPECT_EQ(job->fade_gain(fade, fade), 0.0);
  EXPECT_NEAR(job->fade_gain(fade / 2, fade), 0.5, 1e-15);
}

// The stroke interlock skips the exact excursion while the drive's whole reach keeps the stop
// inside the stroke: that is only sound if the reach bounds every excursion, rounding included.
TEST(ReferenceReach, BoundsEveryExcursionOfTheFade) {
  for (double scale : {1.0, 0.37, 2.5}) {
    auto job = testing::make_job(
        4, 30000,
        [](double t) {
          return control::Setpoint{0, 0.03 * std::sin(7.0 * t) + 0.011 * std::sin(53.0 * t) - 0.004,
                                   0, 0, 0};
        },
        std::make_unique<testing::FeedForwardOnly>());
    job->level_scale = scale;
    job->prepare(kDt, ToyPlant::kEndStop);
    double rlo = 0.0, rhi = 0.0;
    job->reference_reach(rlo, rhi);
    EXPECT_LT(rlo, 0.0);
    EXPECT_GT(rhi, 0.0);
    const std::size_t fade = cycles_of(job->limits.abort_fade_s, kDt);
    double widest_lo = 0.0, widest_hi = 0.0;
    for (std::size_t n = 0; n < job->setpoints.size(); n += 7) {
      double lo = 0.0, hi = 0.0;
      job->reference_excursion(n, fade, lo, hi);
      ASSERT_LE(rlo, lo) << n;
      ASSERT_GE(rhi, hi) << n;
      widest_lo = std::min(widest_lo, lo);
      widest_hi = std::max(widest_hi, hi);
    }
    // The bound is the drive's own extreme (the fade starts at 1), not a loose one.
    EXPECT_NEAR(widest_lo, rlo, 1e-3 * scale);
    EXPECT_NEAR(widest_hi, rhi, 1e-3 * scale);
  }
}

}  // namespace
}  // namespace shakelab::rt

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/signal/reference.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::signal {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(SineSweep, LogSweepFollowsItsInstantaneousFrequencyAndIsTapered) {
  const double dt = 1e-4, T = 10.0;
  const auto a = sine_sweep(1.0, 100.0, T, 2.0, dt, SweepKind::kLogarithmic, 0.5);
  ASSERT_EQ(a.size(), 100001u);
  EXPECT_EQ(a.front(), 0.0);
  EXPECT_NEAR(a.back(), 0.0, 1e-12);
  EXPECT_NEAR(peak_abs(a), 2.0, 1e-3);
  // Zero crossings in the middle second: the log sweep is at f = 10 Hz at t = T/2, so about 20
  // crossings in [4.5, 5.5] s, where f(t) runs 10*100^(+/-0.05) = 7.94..12.59 Hz (integral 20.3).
  int crossings = 0;
  for (std::size_t i = 45000; i < 55000; ++i) crossings += (a[i] < 0) != (a[i + 1] < 0);
  EXPECT_NEAR(crossings, 2.0 * 10.24, 1.5);
  EXPECT_THROW((void)sine_sweep(1.0, 6000.0, T, 1.0, dt), std::invalid_argument);
  EXPECT_THROW((void)sine_sweep(1.0, 10.0, 1.0, 1.0, dt, SweepKind::kLinear, 0.6),
               std::invalid_argument);
}

TEST(SineSweep, LinearSweepPhaseIsTheIntegralOfItsFrequency) {
  const double dt = 1e-3, T = 4.0;
  const auto a = sine_sweep(2.0, 10.0, T, 1.0, dt, SweepKind::kLinear, 0.0);
  for (std::size_t i = 0; i < a.size(); i += 397) {
    const double t = i * dt;
    EXPECT_NEAR(a[i], std::sin(2 * kPi * (2.0 * t + 0.5 * 8.0 * t * t / T)), 1e-9);
  }
}

TEST(Resample, BandLimitedUpsamplingOfABandLimitedRecordIsNearlyExact) {
  // 200 Hz record (an accelerogram's rate) of tones well below its Nyquist, resampled to 1e-4.
  const double dt_in = 5e-3, dt_out = 1e-4;
  const std::size_t n = 2000;  // 10 s
  auto f = [](double t) {
    return std::sin(2 * kPi * 3.0 * t) + 0.5 * std::cos(2 * kPi * 17.3 * t) + 0.2 * t;
  };
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = f(i * dt_in);
  const auto y = resample_record(x, dt_in, dt_out);
  ASSERT_EQ(y.size(), static_cast<std::size_t>(std::llround((n - 1) * dt_in / dt_out)) + 1);
  // Away from the ends (where the non-periodic tone 17.3 Hz rings), error ~1e-3 of the peak.
  double worst = 0.0;
  for (std::size_t i = 10000; i + 10000 < y.size(); ++i) {
    worst = std::max(worst, std::fabs(y[i] - f(i * dt_out)));
  }
  EXPECT_LT(worst, 5e-3);
  // Original samples are reproduced everywhere.
  for (std::size_t i = 0; i < n; i += 50) EXPECT_NEAR(y[i * 50], x[i], 2e-2) << i;
}

TEST(Resample, BandLimitedDownsamplingRemovesContentAboveTheNewNyquist) {
  const double dt_in = 1e-4, dt_out = 1e-2;  // new Nyquist 50 Hz
  const std::size_t n = 100000;              // 10 s, bins at 0.1 Hz
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i * dt_in;
    x[i] = std::sin(2 * kPi * 5.0 * t) + std::sin(2 * kPi * 190.0 * t);  // 190 Hz would alias
  }
  const auto y = resample_record(x, dt_in, dt_out);
  double worst = 0.0;
  for (std::size_t i = 50; i + 50 < y.size(); ++i) {
    worst = std::max(worst, std::fabs(y[i] - std::sin(2 * kPi * 5.0 * i * dt_out)));
  }
  EXPECT_LT(worst, 2e-2);
}

TEST(Resample, CubicIsExactOnQuadraticsAndRejectsBadSteps) {
  std::vector<double> x(50);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 1.0 + 2.0 * i * 0.1 - 3.0 * (i * 0.1) * (i * 0.1);
  const auto y = resample_record(x, 0.1, 0.03, ResampleMethod::kCubic);
  for (std::size_t i = 4; i * 0.03 < 4.8; ++i) {  // interior intervals
    const double t = i * 0.03;
    EXPECT_NEAR(y[i], 1.0 + 2.0 * t - 3.0 * t * t, 1e-12) << t;
  }
  EXPECT_THROW((void)resample_record(x, 0.0, 0.1), std::invalid_argument);
  EXPECT_THROW((void)resample_record({1.0}, 0.1, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::signal

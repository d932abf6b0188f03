// TRS/RRS and PSD acceptance: a measured history that is the reference scaled by g has
// TRS/RRS = g on every line (the oscillator is linear) and a PSD 20 log10(g) dB off; a given
// RRS shape equal to the reference's own spectrum reads 1.
#include "engine/jobs/acceptance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/signal/reference.hpp"
#include "engine/signal/response_spectrum.hpp"

namespace shakelab::jobs {
namespace {

std::vector<double> quake(double dt) {
  auto a = signal::band_limited_random(static_cast<std::size_t>(10.0 / dt), dt, 0.5, 40.0, 4);
  const std::size_t n = a.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(n);
    a[i] *= std::sin(M_PI * t) * std::sin(M_PI * t) * 3.0;
  }
  return a;
}

TEST(Acceptance, ScaledResponseGivesThatRatioOnEveryLine) {
  const double dt = 1e-3;
  const auto ref = quake(dt);
  ResponseSpectrumCriterion c;
  for (double g : {1.0, 1.2, 1.35, 0.85}) {
    std::vector<double> m = ref;
    for (double& v : m) v *= g;
    const auto r = check_response_spectrum(m, ref, dt, c);
    ASSERT_EQ(r.freq_hz.size(), c.points);
    EXPECT_NEAR(r.ratio_min, g, 1e-9);
    EXPECT_NEAR(r.ratio_max, g, 1e-9);
    EXPECT_EQ(r.passed, g >= 0.9 && g <= 1.3) << g;
  }
  // A given shape: the reference's own spectrum on a coarser grid, interpolated log-log.
  c.required_freq_hz = signal::log_frequency_grid(0.5, 50.0, 200);
  c.required_accel_m_s2 = signal::pseudo_accel_spectrum(ref, dt, c.required_freq_hz, 0.05);
  const auto r = check_response_spectrum(ref, ref, dt, c);
  EXPECT_NEAR(r.ratio_min, 1.0, 0.03);
  EXPECT_NEAR(r.ratio_max, 1.0, 0.03);
  c.required_freq_hz = {2.0, 10.0};
  c.required_accel_m_s2 = {1.0, 1.0};
  EXPECT_THROW((void)check_response_spectrum(ref, ref, dt, c), std::invalid_argument);
}

TEST(Acceptance, PsdWorstLineAgainstTheTolerance) {
  const double dt = 1e-3;
  const auto ref = quake(dt);
  std::vector<double> m = ref;
  for (double& v : m) v *= std::sqrt(2.0);  // +3.0103 dB on every line
  PsdCriterion c;
  c.band_lo_hz = 1.0;
  c.band_hi_hz = 30.0;
  auto r = check_psd(m, ref, dt, c);
  EXPECT_NEAR(r.worst_db, 10.0 * std::log10(2.0), 1e-9);
  EXPECT_FALSE(r.passed);
  c.tolerance_db = 3.1;
  EXPECT_TRUE(check_psd(m, ref, dt, c).passed);
  EXPECT_EQ(r.freq_hz.size(), 59u);  // 1..30 Hz every 0.5 Hz
  c.band_lo_hz = 0.1;
  c.band_hi_hz = 0.2;
  EXPECT_THROW((void)check_psd(m, ref, dt, c), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::jobs

#include "engine/signal/integration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/signal/stats.hpp"

namespace shakelab::signal {
namespace {

constexpr double kPi = std::numbers::pi;

// d(t) = w(t) * sum_i A_i sin(2 pi f_i t) with w = sin^4(pi t / T): a displacement that starts
// and ends at rest with four vanishing derivatives, whose spectrum (f_i +/- 2/T) lies well inside
// the integration band. Its acceleration is differentiated analytically below, so the test
// compares the integrator with an independent closed form.
struct Motion {
  double d, v, a;
};
Motion motion(double t, double T) {
  const double f[3] = {2.0, 7.5, 31.0};
  const double A[3] = {0.02, 0.003, 0.0004};
  const double p = kPi / T;
  const double s = std::sin(p * t), c = std::cos(p * t);
  const double w = s * s * s * s;
  const double w1 = 4.0 * s * s * s * c * p;
  const double w2 = (12.0 * s * s * c * c - 4.0 * s * s * s * s) * p * p;
  double g = 0, g1 = 0, g2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double om = 2.0 * kPi * f[i];
    g += A[i] * std::sin(om * t);
    g1 += A[i] * om * std::cos(om * t);
    g2 += -A[i] * om * om * std::sin(om * t);
  }
  return {w * g, w1 * g + w * g1, w2 * g + 2.0 * w1 * g1 + w * g2};
}

TEST(Integration, BandLimitedAccelerationIntegratesToAnalyticDisplacementWithoutDrift) {
  const double dt = 1e-3, T = 20.0;
  const auto n = static_cast<std::size_t>(T / dt) + 1;
  std::vector<double> a(n), v(n), d(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Motion m = motion(i * dt, T);
    a[i] = m.a;
    v[i] = m.v;
    d[i] = m.d;
  }
  const auto r = integrate_band_limited(a, dt, 0.5, 100.0);
  ASSERT_EQ(r.displacement.size(), n);
  // Tolerances: leakage of the sin^4 window below 0.5 Hz is ~1e-6 of the peak.
  EXPECT_LT(rms_difference(r.displacement, d), 1e-4 * peak_abs(d));
  EXPECT_LT(rms_difference(r.velocity, v), 1e-4 * peak_abs(v));
  // No drift: the displacement is back at rest at the end, as the analytic one is.
  EXPECT_LT(std::fabs(r.displacement.back()), 1e-4 * peak_abs(d));
  EXPECT_LT(std::fabs(r.displacement.front()), 1e-4 * peak_abs(d));
}

TEST(Integration, NaiveCumulativeSumOfAnOffsetDriftsButBandLimitedDoesNot) {
  // A small DC offset on the acceleration (a sensor bias) makes a double time integral grow as
  // t^2/2; the band-limited integral ignores it.
  const double dt = 1e-3, T = 20.0;
  const auto n = static_cast<std::size_t>(T / dt) + 1;
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = motion(i * dt, T).a + 0.01;
  const auto r = integrate_band_limited(a, dt, 0.5, 100.0);
  EXPECT_LT(std::fabs(r.displacement.back()), 1e-3);  // naive: 0.01*T^2/2 = 2 m
  EXPECT_THROW((void)integrate_band_limited(a, 0.0, 0.5, 100.0), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::signal

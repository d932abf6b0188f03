#include "engine/rt/velocity_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace shakelab::rt {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-4;

// With consistent x and a (a = x''), the observer's error decays to the Euler discretisation
// error: for a 3 Hz, 10 mm sine the velocity is followed within 0.5 % of its amplitude.
TEST(VelocityEstimator, FollowsAConsistentSine) {
  VelocityEstimator est(2.0);
  const double w = 2 * kPi * 3.0, amp = 0.01;
  double worst = 0.0;
  for (int n = 0; n < 40000; ++n) {
    const double t = n * kDt;
    // Start from rest-consistent values: x = amp*sin(wt) has v(0) = amp*w, which the
    // estimator (starting at 0) must converge to.
    const double v = est.update(amp * std::sin(w * t), -amp * w * w * std::sin(w * t), kDt);
    if (t > 2.0) worst = std::max(worst, std::abs(v - amp * w * std::cos(w * (t + kDt))));
  }
  EXPECT_LT(worst, 0.005 * amp * w);
}

// A constant accelerometer offset ends in the bias state, not in the velocity: a table at
// rest with a +0.05 m/s^2 offset reads zero velocity once the observer has converged.
TEST(VelocityEstimator, AccelerometerBiasDoesNotBecomeVelocity) {
  VelocityEstimator est(2.0);
  double v = 1.0;
  for (int n = 0; n < 100000; ++n) v = est.update(0.0, 0.05, kDt);  // 10 s
  EXPECT_LT(std::abs(v), 1e-6);
  EXPECT_NEAR(est.accel_bias_m_s2(), 0.05, 1e-6);
  EXPECT_NEAR(est.displacement_m(), 0.0, 1e-6);
}

TEST(VelocityEstimator, SkipsNonFiniteReadings) {
  VelocityEstimator est(2.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int n = 0; n < 1000; ++n) est.update(0.0, 0.0, kDt);
  const double v = est.update(nan, nan, kDt);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(est.update(0.0, nan, kDt)));
}

}  // namespace
}  // namespace shakelab::rt

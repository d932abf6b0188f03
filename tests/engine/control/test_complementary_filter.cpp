// The velocity estimate from consistent displacement and acceleration reproduces the true
// velocity; an accelerometer bias gives the bounded error the observer theory predicts
// (2 zeta b / w), not a drift.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/control/complementary_filter.hpp"

namespace shakelab::control {
namespace {

constexpr double kPi = std::numbers::pi;

struct Traj {
  // Sum of a 0.7 Hz and a 13 Hz sine, displacement ~ 30 mm / 0.5 mm.
  static double x(double t) {
    return 0.03 * std::sin(2 * kPi * 0.7 * t) + 5e-4 * std::sin(2 * kPi * 13 * t);
  }
  static double v(double t) {
    return 0.03 * 2 * kPi * 0.7 * std::cos(2 * kPi * 0.7 * t) +
           5e-4 * 2 * kPi * 13 * std::cos(2 * kPi * 13 * t);
  }
  static double a(double t) {
    return -0.03 * std::pow(2 * kPi * 0.7, 2) * std::sin(2 * kPi * 0.7 * t) -
           5e-4 * std::pow(2 * kPi * 13, 2) * std::sin(2 * kPi * 13 * t);
  }
};

TEST(ComplementaryFilter, PassesAKnownTrajectory) {
  const double dt = 1e-4;
  ComplementaryVelocityFilter f(dt, 2.0);
  f.reset(Traj::x(0), Traj::v(0), Traj::a(0));
  double worst = 0.0;
  for (int n = 1; n <= 30000; ++n) {
    const double t = n * dt;
    const double v = f.update(Traj::x(t), Traj::a(t));
    worst = std::max(worst, std::abs(v - Traj::v(t)));
  }
  // Peak velocity ~0.17 m/s. Trapezoidal prediction errs by dt^2 a''/12 per step in v and the
  // correction keeps it bounded: expect well below 1e-6 m/s.
  EXPECT_LT(worst, 1e-6);
}

TEST(ComplementaryFilter, AccelerometerBiasGivesBoundedOffset) {
  const double dt = 1e-4;
  const double fc = 2.0;
  const double zeta = 0.70710678;
  const double bias = 0.1;  // m/s^2
  ComplementaryVelocityFilter f(dt, fc, zeta);
  double v = 0.0;
  for (int n = 0; n < 50000; ++n) v = f.update(0.0, bias);  // table at rest, biased sensor
  const double w = 2 * kPi * fc;
  EXPECT_NEAR(v, 2 * zeta * bias / w, 1e-3 * 2 * zeta * bias / w);
}

TEST(ComplementaryFilter, RejectsBadSettings) {
  EXPECT_THROW(ComplementaryVelocityFilter(0.0, 2.0), std::invalid_argument);
  EXPECT_THROW(ComplementaryVelocityFilter(1e-4, -1.0), std::invalid_argument);
  EXPECT_THROW(ComplementaryVelocityFilter(1e-4, 2000.0), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::control

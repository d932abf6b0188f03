// Eq 21 is the 4th-order backward difference: exact (to rounding) on polynomials of degree <= 4,
// and not on degree 5 (so the exactness check below can fail).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/control/bdf4.hpp"

namespace shakelab::control {
namespace {

double poly(int degree, double t) { return std::pow(1.0 + 3.0 * t, degree) - 0.5 * t; }
double dpoly(int degree, double t) {
  return degree == 0 ? -0.5 : 3.0 * degree * std::pow(1.0 + 3.0 * t, degree - 1) - 0.5;
}

TEST(Bdf4, ExactOnPolynomialsUpToDegreeFour) {
  const double dt = 1e-3;
  for (int degree = 0; degree <= 4; ++degree) {
    Bdf4Differentiator d(dt);
    d.reset(poly(degree, -4 * dt));
    // Prime the history with the polynomial's own past.
    for (int k = -3; k <= -1; ++k) (void)d.update(poly(degree, k * dt));
    for (int n = 0; n < 50; ++n) {
      const double t = n * dt;
      const double est = d.update(poly(degree, t));
      // Rounding: the stencil sums terms of size |y|/dt with weights up to 48/12.
      EXPECT_NEAR(est, dpoly(degree, t), 1e-8 * (1.0 + std::abs(dpoly(degree, t))))
          << "degree " << degree << " t " << t;
    }
  }
}

TEST(Bdf4, NotExactOnDegreeFive) {
  const double dt = 1e-2;
  const double t = 0.1;
  const auto y = [](double s) { return std::pow(s, 5); };
  const double est =
      bdf4_derivative(y(t - 4 * dt), y(t - 3 * dt), y(t - 2 * dt), y(t - dt), y(t), dt);
  // Truncation error of BDF4 is dt^4 y^(5) / 5 = dt^4 * 120 / 5.
  EXPECT_NEAR(est - 5 * std::pow(t, 4), -24.0 * std::pow(dt, 4), 1e-3 * 24.0 * std::pow(dt, 4));
}

TEST(Bdf4, StartsFromRestExactly) {
  Bdf4Differentiator d(1e-4);
  EXPECT_EQ(d.update(0.0), 0.0);
  // A step after rest: the first derivative is 25/12 * step / dt.
  EXPECT_NEAR(d.update(1.0), 25.0 / 12.0 / 1e-4, 1e-9);
}

}  // namespace
}  // namespace shakelab::control

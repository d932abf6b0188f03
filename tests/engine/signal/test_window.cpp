#include "engine/signal/window.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace shakelab::signal {
namespace {

TEST(Window, HannIsZeroAtEndsOneInMiddleAndSymmetric) {
  const auto w = hann_window(101);
  EXPECT_EQ(w.front(), 0.0);
  EXPECT_EQ(w.back(), 0.0);
  EXPECT_NEAR(w[50], 1.0, 1e-15);
  EXPECT_NEAR(w[25], 0.5, 1e-15);  // 0.5*(1-cos(pi/2))
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(w[i], w[w.size() - 1 - i], 1e-15);
}

TEST(Window, TukeyLimitsAreRectangularAndHann) {
  const auto rect = tukey_window(64, 0.0);
  for (double v : rect) EXPECT_EQ(v, 1.0);
  const auto hann = hann_window(64);
  const auto full = tukey_window(64, 1.0);
  for (std::size_t i = 0; i < 64; ++i) EXPECT_NEAR(full[i], hann[i], 1e-12) << i;
  const auto t = tukey_window(1001, 0.2);  // ramps of 100 samples each end
  EXPECT_EQ(t[0], 0.0);
  EXPECT_NEAR(t[50], 0.5, 1e-12);
  EXPECT_EQ(t[100], 1.0);
  EXPECT_EQ(t[500], 1.0);
  EXPECT_THROW(tukey_window(10, 1.5), std::invalid_argument);
}

TEST(Window, SquareDutyHasTheRequestedOnFraction) {
  const auto w = square_duty_window(200000, 0.5);
  double on = 0.0;
  for (double v : w) on += v;
  EXPECT_EQ(on, 100000.0);
  EXPECT_EQ(w[99999], 1.0);
  EXPECT_EQ(w[100000], 0.0);
  EXPECT_THROW(square_duty_window(10, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::signal

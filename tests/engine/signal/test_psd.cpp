#include "engine/signal/psd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "engine/signal/random.hpp"

namespace shakelab::signal {
namespace {

constexpr double kPi = std::numbers::pi;

// White gaussian noise of variance s^2 sampled at fs has the one-sided density 2 s^2 / fs.
// With ~400 segments (50 % overlap, Hann) each line scatters by about 1/sqrt(400 * 0.95)
// ~ 5 %; the mean over 500 lines by ~0.3 %.
TEST(WelchPsd, WhiteNoiseIsFlatAtTwoSigmaSquaredOverFs) {
  const double dt = 1e-3, sigma = 2.0;
  const std::size_t n = 200000;
  Gaussian g(7);
  std::vector<double> x(n);
  for (double& v : x) v = sigma * g();
  const Psd p = welch_psd(x, dt, 1.0);
  EXPECT_EQ(p.segment, 1000u);
  EXPECT_NEAR(p.df_hz, 1.0, 1e-12);
  EXPECT_EQ(p.segments, 399u);
  const double expected = 2.0 * sigma * sigma * dt;
  double mean = 0.0;
  std::size_t lines = 0;
  for (std::size_t k = 2; k + 1 < p.density.size(); ++k) {  // the mean removal empties DC
    EXPECT_NEAR(p.density[k], expected, 0.25 * expected) << "line " << k;
    mean += p.density[k];
    ++lines;
  }
  EXPECT_NEAR(mean / static_cast<double>(lines), expected, 0.01 * expected);
}

// A sine of amplitude A with a whole number of periods per segment: its power A^2/2 sits on
// its line and the two Hann neighbours (density A^2/8, A^2/32, A^2/32 times 1/(df * 3/8)),
// with nothing elsewhere.
TEST(WelchPsd, SinePowerSitsOnItsLineAndItsHannNeighbours) {
  const double dt = 1e-3, A = 3.0, f = 25.0;
  const std::size_t n = 20000;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = A * std::sin(2 * kPi * f * static_cast<double>(i) * dt);
  const Psd p = welch_psd(x, dt, 0.5);
  const std::size_t k = 50;  // 25 Hz at 0.5 Hz per line
  const double band = (p.density[k - 1] + p.density[k] + p.density[k + 1]) * p.df_hz;
  EXPECT_NEAR(band, A * A / 2.0, 1e-9 * A * A);
  EXPECT_NEAR(p.density[k] / p.density[k + 1], 4.0, 1e-9);
  for (std::size_t j = 0; j < p.density.size(); ++j) {
    if (j + 1 < k || j > k + 1) {
      EXPECT_LT(p.density[j], 1e-20) << "line " << j;
    }
  }
}

// Parseval per segment: sum(density) * df = mean over segments of sum((w (x - mean))^2)/sum(w^2).
TEST(WelchPsd, ParsevalHoldsExactly) {
  const double dt = 0.01;
  Gaussian g(3);
  std::vector<double> x(1234);
  for (double& v : x) v = 0.3 + g();
  const Psd p = welch_psd(x, dt, 0.4);  // 250-sample segments
  ASSERT_EQ(p.segment, 250u);
  double total = 0.0;
  for (double d : p.density) total += d * p.df_hz;
  double expected = 0.0, sw2 = 0.0;
  std::vector<double> w(250);
  for (std::size_t i = 0; i < 250; ++i) {
    w[i] = 0.5 * (1 - std::cos(2 * kPi * static_cast<double>(i) / 250.0));
    sw2 += w[i] * w[i];
  }
  std::size_t segs = 0;
  for (std::size_t s = 0; s + 250 <= x.size(); s += 125, ++segs) {
    double m = 0.0;
    for (std::size_t i = 0; i < 250; ++i) m += x[s + i] / 250.0;
    for (std::size_t i = 0; i < 250; ++i) expected += std::pow(w[i] * (x[s + i] - m), 2) / sw2;
  }
  EXPECT_EQ(p.segments, segs);
  EXPECT_NEAR(total, expected / static_cast<double>(segs), 1e-12 * total);
}

TEST(WelchPsd, RefusesBadArguments) {
  const std::vector<double> x(100, 1.0);
  EXPECT_THROW((void)welch_psd(x, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW((void)welch_psd(x, 0.01, 0.0), std::invalid_argument);
  EXPECT_THROW((void)welch_psd(x, 0.01, 0.5), std::invalid_argument);  // needs 200 samples
  EXPECT_THROW((void)welch_psd(x, 0.01, NAN), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::signal

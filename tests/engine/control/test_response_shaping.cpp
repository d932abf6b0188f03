// IF shaping of the improved variant: the advance is an exact phase exp(j w a dt); the
// smoothing leaves a response linear in f unchanged (symmetric average), shrinks bin-to-bin
// scatter by about sqrt(bins averaged), and leaves everything below its onset alone.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "engine/control/response_shaping.hpp"

namespace shakelab::control {
namespace {

sysid::FrequencyResponse grid(double df, double f_max) {
  sysid::FrequencyResponse r;
  for (double f = 0; f <= f_max + 1e-9; f += df) {
    r.freq_hz.push_back(f);
    r.inv.emplace_back(f > 0.05 && f < 100.0 ? 1000.0 + 3.0 * f : 0.0,
                       f > 0.05 && f < 100.0 ? 2.0 * f : 0.0);
  }
  r.af = r.frf = r.inv;
  r.coherence.assign(r.inv.size(), 1.0);
  return r;
}

TEST(ResponseShaping, AdvanceIsAnExactPhase) {
  const auto r = grid(0.05, 120.0);
  ResponseShaping s;
  s.smoothing_rel_halfwidth = 0.0;
  s.advance_samples = 1.0;
  const auto out = shape_response(r, 1e-4, s);
  for (std::size_t k = 0; k < r.inv.size(); k += 97) {
    const auto expect = r.inv[k] * std::polar(1.0, 2 * std::numbers::pi * r.freq_hz[k] * 1e-4);
    EXPECT_NEAR(std::abs(out.inv[k] - expect), 0.0, 1e-9 * (1 + std::abs(expect)));
  }
}

TEST(ResponseShaping, SmoothingKeepsLinearResponsesAndShrinksScatter) {
  auto r = grid(0.05, 120.0);
  const auto clean = r.inv;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 50.0);
  for (auto& v : r.inv)
    if (v != std::complex<double>{}) v += std::complex<double>(n(rng), n(rng));
  ResponseShaping s;
  s.advance_samples = 0.0;
  const auto lin = shape_response(grid(0.05, 120.0), 1e-4, s);
  const auto out = shape_response(r, 1e-4, s);
  double before = 0, after = 0;
  int cnt = 0;
  for (std::size_t k = 0; k < r.inv.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f < 10.0) EXPECT_EQ(out.inv[k], r.inv[k]) << f;  // below 0.75 x onset: untouched
    if (f > 40.0 && f < 90.0) {
      // Linear in f: the symmetric average is exact (rounding only).
      EXPECT_NEAR(std::abs(lin.inv[k] - clean[k]), 0.0, 1e-9 * std::abs(clean[k])) << f;
      before += std::norm(r.inv[k] - clean[k]);
      after += std::norm(out.inv[k] - clean[k]);
      ++cnt;
    }
  }
  // 40-90 Hz averages 2*floor(0.03 f / df) + 1 = 49..107 bins: scatter down 7x-10x (rms).
  EXPECT_LT(std::sqrt(after / before), 1.0 / 5.0);
  EXPECT_GT(std::sqrt(after / before), 1.0 / 15.0);
  ResponseShaping bad;
  bad.advance_samples = -1;
  EXPECT_THROW((void)shape_response(r, 1e-4, bad), std::invalid_argument);
}

TEST(ResponseShaping, LocalQuadraticKeepsCurvatureTheMeanFlattens) {
  // IF = c (f - 60)^2 + 1000 over 40-90 Hz: the +/-3 % moving average is biased by
  // c h^2 (M+1)/(3M)... ~ c (0.03 f)^2 / 3; the local parabola is exact.
  auto r = grid(0.05, 120.0);
  for (std::size_t k = 0; k < r.inv.size(); ++k) {
    const double f = r.freq_hz[k];
    if (r.inv[k] != std::complex<double>{}) r.inv[k] = {1000.0 + 2.0 * (f - 60) * (f - 60), 5.0};
  }
  IfShaping s;
  s.advance_samples = 0.0;
  s.fit_order = 2;
  const auto quad = shape_response(r, 1e-4, s);
  s.fit_order = 0;
  const auto mean = shape_response(r, 1e-4, s);
  for (std::size_t k = 0; k < r.inv.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f < 40.0 || f > 90.0) continue;
    ASSERT_NEAR(std::abs(quad.inv[k] - r.inv[k]), 0.0, 1e-6 * std::abs(r.inv[k])) << f;
    const double h = 0.03 * f;  // half-width, Hz
    EXPECT_NEAR(std::real(mean.inv[k] - r.inv[k]), 2.0 * h * h / 3.0, 0.1 * 2.0 * h * h / 3.0) << f;
  }
  s.fit_order = 1;
  EXPECT_THROW((void)shape_response(r, 1e-4, s), std::invalid_argument);
}

TEST(ResponseShaping, CoherenceWeightingIgnoresBinsThatAreNoise) {
  // One bin in 50 is wild but has coherence 0.01: with weighting it barely moves its
  // neighbours (weight 0.01/0.99 against 99 for gamma^2 = 0.99), without it it does.
  auto r = grid(0.05, 120.0);
  const auto clean = r.inv;
  for (std::size_t k = 0; k < r.inv.size(); ++k) {
    r.coherence[k] = 0.99;
    if (k % 50 == 0 && r.inv[k] != std::complex<double>{}) {
      r.inv[k] += 1e4;
      r.coherence[k] = 0.01;
    }
  }
  IfShaping s;
  s.advance_samples = 0.0;
  s.coherence_weighted = true;
  const auto w = shape_response(r, 1e-4, s);
  s.coherence_weighted = false;
  const auto u = shape_response(r, 1e-4, s);
  double ew = 0, eu = 0;
  for (std::size_t k = 0; k < r.inv.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f < 40.0 || f > 90.0) continue;
    ew = std::max(ew, std::abs(w.inv[k] - clean[k]));
    eu = std::max(eu, std::abs(u.inv[k] - clean[k]));
  }
  EXPECT_LT(ew, 0.5);    // 1e4 x 1e-4 relative weight x 1-3 wild bins in a window
  EXPECT_GT(eu, 100.0);  // 1e4 / (49..107 bins)
}

}  // namespace
}  // namespace shakelab::control

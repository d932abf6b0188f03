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

}  // namespace
}  // namespace shakelab::control

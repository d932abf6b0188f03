// Estimators H1, H2, Hv and coherence against the analytical FRF of a known linear system: a
// lightly damped digital resonator (biquad), excited by blocks of white noise over the first
// half of each block (as the identification does), with measurement noise added to the input
// and/or output. Expected biases for uncorrelated noise of spectra Nxx (input), Nyy (output):
//   H1 -> H / (1 + Nxx/Sxx)            (low; independent of Nyy)
//   H2 -> H * (1 + Nyy/(|H|^2 Sxx))    (high; independent of Nxx)
//   Hv (kappa = Nyy/Nxx) -> H          (consistent), always |H1| <= |Hv| <= |H2|.
#include "engine/sysid/spectral.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/signal/random.hpp"

namespace shakelab::sysid {
namespace {

constexpr std::size_t kN = 2048;
constexpr double kDt = 1e-3;

// Resonator pole radius 0.98 at 0.05 cycles/sample: decays by 0.98^1024 ~ 1e-9 in half a block.
struct Biquad {
  double b0 = 0.2, b1 = 0.1, b2 = -0.05;
  double a1 = -2 * 0.98 * std::cos(2 * std::numbers::pi * 0.05), a2 = 0.98 * 0.98;
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  double step(double x) {
    const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    return y;
  }
  std::complex<double> frf(std::size_t k) const {
    const std::complex<double> zi = std::polar(1.0, -2 * std::numbers::pi * k / double(kN));
    return (b0 + b1 * zi + b2 * zi * zi) / (1.0 + a1 * zi + a2 * zi * zi);
  }
};

struct Experiment {
  CrossSpectra noisy;  // measured (noisy) spectra
  CrossSpectra clean;  // noise-free spectra of the same blocks (gives Sxx)
  Biquad sys;
};

Experiment run(int blocks, double sigma_in, double sigma_out, std::uint64_t seed) {
  Experiment e;
  signal::Gaussian g(seed), gn(seed + 1000);
  SpectralAccumulator noisy(kN, kDt), clean(kN, kDt);
  std::vector<double> x(kN), y(kN), xm(kN), ym(kN);
  for (int b = 0; b < blocks; ++b) {
    for (std::size_t i = 0; i < kN; ++i) {
      x[i] = i < kN / 2 ? g() : 0.0;
      y[i] = e.sys.step(x[i]);
      xm[i] = x[i] + sigma_in * gn();
      ym[i] = y[i] + sigma_out * gn();
    }
    noisy.add_block(xm.data(), ym.data());
    clean.add_block(x.data(), y.data());
  }
  e.noisy = noisy.result();
  e.clean = clean.result();
  return e;
}

// Bins of the resonator's useful band (skip DC and the highest bins where |H| is tiny).
constexpr std::size_t kLo = 5, kHi = 600;

TEST(Spectral, NoiseFreeEstimatorsAreExactAndCoherenceIsOne) {
  const Experiment e = run(8, 0.0, 0.0, 1);
  const auto a = h1(e.noisy), b = h2(e.noisy), c = hv(e.noisy);
  const auto coh = coherence(e.noisy);
  EXPECT_EQ(e.noisy.blocks, 8);
  EXPECT_DOUBLE_EQ(e.noisy.df_hz, 1.0 / (kN * kDt));
  for (std::size_t k = 1; k < kN / 2; ++k) {
    const auto h = e.sys.frf(k);
    // The response has decayed to ~1e-9 by the block end: the block holds the whole linear
    // convolution, so Y = H X bin by bin (no leakage without any window).
    EXPECT_LT(std::abs(a[k] - h), 1e-7 * std::abs(h) + 1e-12) << k;
    EXPECT_LT(std::abs(b[k] - h), 1e-7 * std::abs(h) + 1e-12) << k;
    EXPECT_LT(std::abs(c[k] - h), 1e-7 * std::abs(h) + 1e-12) << k;
    EXPECT_GT(coh[k], 1.0 - 1e-10) << k;
  }
}

double mean_abs_ratio(const std::vector<std::complex<double>>& est, const Biquad& s) {
  double acc = 0.0;
  for (std::size_t k = kLo; k < kHi; ++k) acc += std::abs(est[k] / s.frf(k));
  return acc / (kHi - kLo);
}

TEST(Spectral, InputNoiseBiasesH1LowByTheNoiseToSignalRatio) {
  // Unit-variance white over half the block: Sxx ~ N/2 per bin; Nxx = N*sigma^2.
  // sigma^2 = 0.125 -> Nxx/Sxx = 0.25 -> |H1/H| = 0.8.
  const Experiment e = run(200, std::sqrt(0.125), 0.0, 2);
  const auto a = h1(e.noisy);
  double expected = 0.0;
  for (std::size_t k = kLo; k < kHi; ++k) {
    const double nxx = kN * 0.125;
    expected += 1.0 / (1.0 + nxx / e.clean.gxx[k]);
  }
  expected /= (kHi - kLo);
  EXPECT_NEAR(expected, 0.8, 0.02);
  EXPECT_NEAR(mean_abs_ratio(a, e.sys), expected, 0.01);
  // H2 is unaffected by input noise (only scatter), Hv with kappa -> 0 tends to H2.
  EXPECT_NEAR(mean_abs_ratio(h2(e.noisy), e.sys), 1.0, 0.02);
}

TEST(Spectral, OutputNoiseBiasesH2HighAndLeavesH1Unbiased) {
  const double sigma_out = 0.05;
  const Experiment e = run(200, 0.0, sigma_out, 3);
  const auto b = h2(e.noisy);
  double expected = 0.0;
  for (std::size_t k = kLo; k < kHi; ++k) {
    const double nyy = kN * sigma_out * sigma_out;
    expected += 1.0 + nyy / (std::norm(e.sys.frf(k)) * e.clean.gxx[k]);
  }
  expected /= (kHi - kLo);
  EXPECT_GT(expected, 1.05);  // the test is only meaningful if the bias is visible
  EXPECT_NEAR(mean_abs_ratio(b, e.sys), expected, 0.02 * expected);
  EXPECT_NEAR(mean_abs_ratio(h1(e.noisy), e.sys), 1.0, 0.01);
}

TEST(Spectral, HvWithTheNoiseRatioIsConsistentAndLiesBetweenH1AndH2) {
  const double si = std::sqrt(0.125), so = 0.05;
  const Experiment e = run(200, si, so, 4);
  const double kappa = (so * so) / (si * si);
  const auto a = h1(e.noisy), b = h2(e.noisy), c = hv(e.noisy, kappa);
  const double r1 = mean_abs_ratio(a, e.sys), r2 = mean_abs_ratio(b, e.sys);
  const double rv = mean_abs_ratio(c, e.sys);
  EXPECT_LT(r1, 0.85);
  EXPECT_GT(r2, 1.05);
  EXPECT_NEAR(rv, 1.0, 0.02);
  for (std::size_t k = kLo; k < kHi; ++k) {
    EXPECT_LE(std::abs(a[k]), std::abs(c[k]) * (1 + 1e-12)) << k;
    EXPECT_LE(std::abs(c[k]), std::abs(b[k]) * (1 + 1e-12)) << k;
    EXPECT_NEAR(std::arg(c[k] / a[k]), 0.0, 1e-9) << k;  // Hv has H1's phase
  }
  // Unscaled Hv (kappa = 1, i.e. assuming equal noise) still lies between H1 and H2.
  const double ru = mean_abs_ratio(hv(e.noisy, 1.0), e.sys);
  EXPECT_GE(ru, r1);
  EXPECT_LE(ru, r2);
}

TEST(Spectral, CoherenceDropsWithNoiseAsPredicted) {
  // Input noise only: gamma^2 = Sxx/(Sxx+Nxx) = 0.8 on average.
  const Experiment e = run(200, std::sqrt(0.125), 0.0, 5);
  const auto coh = coherence(e.noisy);
  double m = 0.0;
  for (std::size_t k = kLo; k < kHi; ++k) m += coh[k];
  m /= (kHi - kLo);
  EXPECT_NEAR(m, 0.8, 0.02);
}

}  // namespace
}  // namespace shakelab::sysid

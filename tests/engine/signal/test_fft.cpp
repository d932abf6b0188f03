#include "engine/signal/fft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace shakelab::signal {
namespace {

// Direct O(N^2) DFT: the independent reference for the FFTW wrapper.
std::vector<std::complex<double>> naive_dft(const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<std::complex<double>> out(n / 2 + 1);
  for (std::size_t k = 0; k < out.size(); ++k) {
    std::complex<double> s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double ph = -2.0 * std::numbers::pi * static_cast<double>(k * i) / n;
      s += x[i] * std::complex<double>(std::cos(ph), std::sin(ph));
    }
    out[k] = s;
  }
  return out;
}

class FftSizes : public ::testing::TestWithParam<std::size_t> {};

TEST_P(FftSizes, ForwardMatchesDirectDftAndInverseRestoresInput) {
  const std::size_t n = GetParam();
  std::mt19937_64 rng(42);
  std::normal_distribution<double> nd;
  std::vector<double> x(n);
  for (auto& v : x) v = nd(rng);
  RealFft fft(n);
  ASSERT_EQ(fft.bins(), n / 2 + 1);
  const auto X = fft.forward(x);
  const auto ref = naive_dft(x);
  for (std::size_t k = 0; k < X.size(); ++k) {
    EXPECT_NEAR(std::abs(X[k] - ref[k]), 0.0, 1e-10 * std::sqrt(double(n))) << "bin " << k;
  }
  const auto y = fft.inverse(X);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(y[i], x[i], 1e-12) << "sample " << i;
}

INSTANTIATE_TEST_SUITE_P(EvenOddPrime, FftSizes, ::testing::Values(1, 2, 7, 64, 100, 257));

TEST(Fft, InverseDoesNotDestroyItsInputAndMovedFromIsEmpty) {
  RealFft fft(16);
  std::vector<std::complex<double>> X(fft.bins(), {1.0, 0.0});
  const auto copy = X;
  (void)fft.inverse(X);
  EXPECT_EQ(X, copy);
  RealFft moved(std::move(fft));
  EXPECT_EQ(moved.size(), 16u);
  EXPECT_EQ(fft.size(), 0u);  // NOLINT(bugprone-use-after-move): documented moved-from state
}

TEST(Fft, RejectsBadSizes) {
  EXPECT_THROW(RealFft(0), std::invalid_argument);
  RealFft fft(8);
  EXPECT_THROW((void)fft.forward(std::vector<double>(7)), std::invalid_argument);
}

TEST(Fft, NextFastSizeHasOnlySmallFactors) {
  EXPECT_EQ(next_fast_size(1), 1u);
  EXPECT_EQ(next_fast_size(7), 8u);
  EXPECT_EQ(next_fast_size(200000), 200000u);
  EXPECT_EQ(next_fast_size(200001), 202500u);
}

}  // namespace
}  // namespace shakelab::signal

// The noise generator's distribution: moments and tail mass of N(0, 1), tested on 10^6 draws.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/gaussian_rng.hpp"

namespace shakelab::io {
namespace {

TEST(GaussianRng, MomentsAndTailsOfStandardNormal) {
  GaussianRng rng(123);
  const int n = 1000000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  int beyond2 = 0, beyond3 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    s1 += z;
    s2 += z * z;
    s3 += z * z * z;
    s4 += z * z * z * z;
    beyond2 += std::abs(z) > 2.0;
    beyond3 += std::abs(z) > 3.0;
  }
  const double mean = s1 / n, var = s2 / n, skew = s3 / n, kurt = s4 / n;
  // Standard errors at n = 1e6: mean 1e-3, variance 1.4e-3, skewness 2.4e-3, kurtosis
  // 4.9e-3; tolerances are 5 standard errors.
  EXPECT_NEAR(mean, 0.0, 5e-3);
  EXPECT_NEAR(var, 1.0, 7e-3);
  EXPECT_NEAR(skew, 0.0, 1.2e-2);
  EXPECT_NEAR(kurt, 3.0, 5e-2);  // kurtosis se is sqrt(96/n) ~ 1e-2
  // P(|z| > 2) = 0.0455, P(|z| > 3) = 0.0027; binomial sd 2.1e-4 and 5.2e-5.
  EXPECT_NEAR(beyond2 / static_cast<double>(n), 0.0455, 1.1e-3);
  EXPECT_NEAR(beyond3 / static_cast<double>(n), 0.0027, 2.6e-4);
}

TEST(GaussianRng, SuccessiveDrawsUncorrelated) {
  GaussianRng rng(5);
  const int n = 200000;
  double prev = rng.normal(), acc = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    acc += z * prev;
    prev = z;
  }
  EXPECT_NEAR(acc / n, 0.0, 5.0 / std::sqrt(n));  // 5 standard errors
}

TEST(GaussianRng, SeedDeterminesSequence) {
  GaussianRng a(99), b(99), c(100);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double za = a.normal();
    EXPECT_EQ(za, b.normal());
    differs |= (za != c.normal());
  }
  EXPECT_TRUE(differs);
  a.seed(99);
  GaussianRng fresh(99);
  EXPECT_EQ(a.normal(), fresh.normal());
}

}  // namespace
}  // namespace shakelab::io

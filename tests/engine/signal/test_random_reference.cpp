#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::signal {
namespace {

TEST(RandomReference, BandLimitedRandomHasEnergyOnlyInBand) {
  const std::size_t n = 8000;
  const double dt = 1e-3;  // df = 0.125 Hz
  const auto x = band_limited_random(n, dt, 5.0, 40.0, 7);
  EXPECT_NEAR(rms(x), 1.0, 1e-12);
  RealFft fft(n);
  const auto X = fft.forward(x);
  double in = 0.0, out = 0.0;
  for (std::size_t k = 0; k < X.size(); ++k) {
    const double f = k / (n * dt);
    (f >= 5.0 && f <= 40.0 ? in : out) += std::norm(X[k]);
  }
  EXPECT_LT(out, 1e-20 * in);
  // Random phase: every in-band bin has the same magnitude (flat spectrum).
  const double m0 = std::abs(X[40]);  // 5 Hz
  for (std::size_t k = 40; k <= 320; ++k) EXPECT_NEAR(std::abs(X[k]), m0, 1e-9 * m0) << k;
}

TEST(RandomReference, PaperReferenceIsScaledExactlyAndHasPaperLikePeaks) {
  RandomReferenceSpec spec;  // 1-80 Hz, 20 s, 1e-4 s, Hann, 25 m/s^2 peak
  const auto a = random_reference(spec);
  ASSERT_EQ(a.size(), 200000u);
  EXPECT_NEAR(peak_abs(a), 25.0, 1e-12);
  EXPECT_EQ(a.front(), 0.0);  // Hann: null at the block ends
  EXPECT_EQ(a.back(), 0.0);
  const auto st = reference_stats(a, spec.dt_s, 0.5, 100.0);
  // Paper: about 30 mm and 0.4 m/s; acceptance is within 20 %.
  EXPECT_NEAR(st.peak_displacement_m, 0.030, 0.006);
  EXPECT_NEAR(st.peak_velocity_m_s, 0.4, 0.08);
}

TEST(RandomReference, SameSeedSameSignalOtherSeedOtherSignal) {
  RandomReferenceSpec spec;
  spec.duration_s = 2.0;
  const auto a = random_reference(spec);
  const auto b = random_reference(spec);
  EXPECT_EQ(a, b);
  spec.seed = 2;
  const auto c = random_reference(spec);
  EXPECT_GT(rms_difference(a, c), 0.1 * rms(a));
}

TEST(RandomReference, RmsScalingAndBadInput) {
  RandomReferenceSpec spec;
  spec.duration_s = 2.0;
  spec.scale = ScaleKind::kRms;
  spec.target = 3.0;
  EXPECT_NEAR(rms(random_reference(spec)), 3.0, 1e-12);
  spec.band_hi_hz = 6000.0;  // above Nyquist of 1e-4 s
  EXPECT_THROW((void)random_reference(spec), std::invalid_argument);
  EXPECT_THROW((void)band_limited_random(100, 1e-3, 20.0, 10.0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::signal

#include "engine/sysid/excitation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::sysid {
namespace {

IdentificationSettings small_settings() {
  IdentificationSettings s;
  s.blocks = 3;
  s.block_duration_s = 4.0;
  return s;
}

TEST(Excitation, PeakIsTheAmplitudeAndSecondHalfIsZero) {
  const auto s = small_settings();
  const double dt = 1e-4;
  const auto u = identification_excitation(s, dt);
  const std::size_t n = block_samples(s, dt);
  ASSERT_EQ(u.size(), 3 * n);
  for (int b = 0; b < 3; ++b) {
    std::span<const double> blk(u.data() + b * n, n);
    EXPECT_NEAR(signal::peak_abs(blk), 0.02, 1e-15);
    EXPECT_NEAR(signal::peak_abs(blk.subspan(0, n / 2)), 0.02, 1e-15);
    EXPECT_EQ(signal::peak_abs(blk.subspan(n / 2)), 0.0);
    // Zero net voltage over the excited part (no block-to-block drift of the table).
    double sum = 0.0;
    for (double v : blk) sum += v;
    EXPECT_NEAR(sum, 0.0, 1e-12);
    // Gaussian-like crest factor: rms of the excited half about 1/3.5 .. 1/5 of the peak.
    const double r = signal::rms(blk.subspan(0, n / 2));
    EXPECT_GT(r, 0.02 / 5.5);
    EXPECT_LT(r, 0.02 / 2.5);
  }
}

TEST(Excitation, BlocksDifferAndTheSeedReproducesThem) {
  const auto s = small_settings();
  const auto a = excitation_block(s, 1e-4, 0);
  const auto b = excitation_block(s, 1e-4, 1);
  EXPECT_EQ(a, excitation_block(s, 1e-4, 0));
  EXPECT_GT(signal::rms_difference(a, b), 0.5 * signal::rms(a));
  auto s2 = s;
  s2.seed = 99;
  EXPECT_GT(signal::rms_difference(a, excitation_block(s2, 1e-4, 0)), 0.5 * signal::rms(a));
}

TEST(Excitation, SpectrumOfTheExcitedPartIsInBand) {
  // Before the duty window the block is exactly band-limited; the window spreads it by about
  // 1/(duty*T). Check most energy stays in band 0.1..100 Hz.
  auto s = small_settings();
  const double dt = 1e-3;
  const auto u = excitation_block(s, dt, 0);
  signal::RealFft fft(u.size());
  const auto U = fft.forward(u);
  double in = 0.0, total = 0.0;
  for (std::size_t k = 0; k < U.size(); ++k) {
    const double f = k / (u.size() * dt);
    total += std::norm(U[k]);
    if (f <= 105.0) in += std::norm(U[k]);
  }
  EXPECT_GT(in / total, 0.98);
}

TEST(Excitation, ShapedIsTheFlatDrawTimesTheSpoolCornerBinForBin) {
  // Issue 19: with no gate (duty 1) the shaped block's spectrum is exactly the flat one's times
  // |1 + j f/fc| (the mean removal only touches DC).
  auto s = small_settings();
  s.duty_cycle = 1.0;
  const double dt = 1e-4;
  const auto flat = excitation_block(s, dt, 1);
  s.excitation = ExcitationKind::kShaped;
  const auto shaped = excitation_block(s, dt, 1);
  signal::RealFft fft(flat.size());
  const auto F = fft.forward(flat), S = fft.forward(shaped);
  const double df = 1.0 / (static_cast<double>(flat.size()) * dt);
  int checked = 0;
  for (std::size_t k = 1; k < F.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    if (std::abs(F[k]) < 1e-12 * std::abs(F[1]) + 1e-300) continue;
    const double want = std::sqrt(1.0 + (f / s.shaped_corner_hz) * (f / s.shaped_corner_hz));
    ASSERT_NEAR(std::abs(S[k] / F[k]), want, 1e-9 * want) << f;
    ASSERT_NEAR(std::arg(S[k] / F[k]), 0.0, 1e-9) << f;
    ++checked;
  }
  EXPECT_GT(checked, 390);  // 0.1-100 Hz at df = 0.25 Hz
  // Its peak exceeds the flat drive's amplitude: about 3-5x for a 16 Hz corner and 100 Hz band.
  EXPECT_GT(signal::peak_abs(shaped), 2.0 * s.amplitude_v);
  EXPECT_NEAR(signal::peak_abs(flat), s.amplitude_v, 1e-15);
  EXPECT_DOUBLE_EQ(shaped_gain(s, 0.0), 1.0);
  s.excitation = ExcitationKind::kFlat;
  EXPECT_DOUBLE_EQ(shaped_gain(s, 80.0), 1.0);
}

TEST(Excitation, ShapedKeepsTheGateAndTheZeroMean) {
  auto s = small_settings();
  s.excitation = ExcitationKind::kShaped;
  const double dt = 1e-4;
  const auto u = excitation_block(s, dt, 0);
  const std::size_t n = u.size(), on = n / 2;
  double mean = 0.0;
  for (std::size_t i = 0; i < on; ++i) mean += u[i];
  EXPECT_NEAR(mean / static_cast<double>(on), 0.0, 1e-15);
  for (std::size_t i = on; i < n; ++i) ASSERT_EQ(u[i], 0.0) << i;
}

TEST(Excitation, RejectsBadSettingsWithTheNumbers) {
  auto s = small_settings();
  s.duty_cycle = 1.5;
  try {
    (void)identification_excitation(s, 1e-4);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1.5"), std::string::npos) << e.what();
  }
  s = small_settings();
  s.band_hi_hz = 6000.0;
  EXPECT_THROW((void)identification_excitation(s, 1e-4), std::invalid_argument);
  EXPECT_THROW((void)excitation_block(small_settings(), 1e-4, 3), std::invalid_argument);
  s = small_settings();
  s.excitation = ExcitationKind::kShaped;
  s.shaped_corner_hz = 0.0;
  EXPECT_THROW((void)identification_excitation(s, 1e-4), std::invalid_argument);
  s = small_settings();
  s.rest_duration_s = 0.001;  // 10 samples: too short for a noise floor
  EXPECT_THROW(validate(s, 1e-4), std::invalid_argument);
  s.rest_duration_s = -1.0;
  EXPECT_THROW(validate(s, 1e-4), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::sysid

// Drive calculation against an analytic IF: with IF = m j w (a pure mass, F' = m da/dt) the
// drive of a sum of bin-centred sines is m times its analytic derivative, circularly; with a
// constant IF both convolutions return the scaled input. Interpolation onto a finer grid.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/control/drive.hpp"

namespace shakelab::control {
namespace {

constexpr double kPi = std::numbers::pi;

sysid::FrequencyResponse mass_if(double mass, double df, double f_max) {
  sysid::FrequencyResponse r;
  for (double f = df; f <= f_max + 1e-9; f += df) {
    r.freq_hz.push_back(f);
    r.inv.emplace_back(0.0, mass * 2 * kPi * f);
  }
  return r;
}

TEST(Drive, PureMassIfGivesMassTimesJerk) {
  const double dt = 1e-3;
  const std::size_t n = 4000;  // 4 s: bins every 0.25 Hz
  const double mass = 5080.0;
  std::vector<double> a(n);
  const double f1 = 2.5, f2 = 31.75;  // on bins
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i * dt;
    a[i] = 3.0 * std::sin(2 * kPi * f1 * t) + 1.5 * std::cos(2 * kPi * f2 * t + 0.3);
  }
  const auto r = mass_if(mass, 0.25, 100.0);
  const auto dp = fl_drive(a, dt, r, DriveConvolution::kCircular);
  double worst = 0.0, peak = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i * dt;
    const double jerk = 3.0 * 2 * kPi * f1 * std::cos(2 * kPi * f1 * t) -
                        1.5 * 2 * kPi * f2 * std::sin(2 * kPi * f2 * t + 0.3);
    worst = std::max(worst, std::abs(dp[i] - mass * jerk));
    peak = std::max(peak, std::abs(mass * jerk));
  }
  EXPECT_LT(worst, 1e-9 * peak);
}

TEST(Drive, ConstantIfScalesBothConvolutions) {
  const double dt = 1e-3;
  const std::size_t n = 1000;
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = std::sin(2 * kPi * 10 * i * dt);
  sysid::FrequencyResponse r;
  // Gain 2 everywhere from DC-adjacent to Nyquist, on a grid coarser than either FFT's.
  for (double f = 0.1; f <= 600.0; f += 0.5) {
    r.freq_hz.push_back(f);
    r.inv.emplace_back(2.0, 0.0);
  }
  for (auto conv : {DriveConvolution::kCircular, DriveConvolution::kLinear}) {
    const auto out = fl_drive(a, dt, r, conv);
    // The signal is zero-mean over whole periods, so removing DC costs nothing; the linear
    // case sees the block truncated at its ends, which a constant IF does not smear.
    for (std::size_t i = 0; i < n; ++i) ASSERT_NEAR(out[i], 2 * a[i], 1e-9) << i;
  }
}

TEST(Drive, LinearConvolutionDoesNotWrap) {
  // A pure delay of 5 samples as an IF: circular wraps the last 5 samples to the front,
  // linear (zero-padded) does not.
  const double dt = 1e-3;
  const std::size_t n = 200;
  std::vector<double> a(n, 0.0);
  a[n - 2] = 1.0;
  const double delay = 5 * dt;
  auto make = [&](std::size_t fft_n) {
    sysid::FrequencyResponse r;
    const double df = 1.0 / (fft_n * dt);
    for (std::size_t k = 1; k <= fft_n / 2; ++k) {
      const double f = k * df;
      r.freq_hz.push_back(f);
      r.inv.push_back(std::polar(1.0, -2 * kPi * f * delay));
    }
    return r;
  };
  SpectralFilter circ(n, dt, DriveConvolution::kCircular);
  auto rc = make(circ.fft_size());
  circ.set_response(rc.freq_hz, rc.inv);
  const auto yc = circ.apply(a);
  SpectralFilter lin(n, dt, DriveConvolution::kLinear);
  auto rl = make(lin.fft_size());
  lin.set_response(rl.freq_hz, rl.inv);
  const auto yl = lin.apply(a);
  // Circular: the impulse lands at (n-2+5) mod n = 3 (minus the removed DC, 1/n).
  EXPECT_NEAR(yc[3], 1.0 - 1.0 / n, 0.02);
  // Linear: nothing at the front.
  double front = 0.0;
  for (std::size_t i = 0; i < 10; ++i) front = std::max(front, std::abs(yl[i]));
  EXPECT_LT(front, 0.02);
}

TEST(Drive, InterpolationOntoFinerGrid) {
  const std::vector<double> f{1.0, 2.0, 3.0};
  const std::vector<std::complex<double>> h{{1, 0}, {3, -2}, {5, 0}};
  const auto g = interpolate_response(f, h, 8, 0.5);
  EXPECT_EQ(g[0], std::complex<double>(0, 0));                            // DC
  EXPECT_EQ(g[1], std::complex<double>(0, 0));                            // 0.5 Hz: below the grid
  EXPECT_NEAR(std::abs(g[3] - std::complex<double>(2, -1)), 0.0, 1e-12);  // 1.5 Hz
  EXPECT_NEAR(std::abs(g[6] - std::complex<double>(5, 0)), 0.0, 1e-12);   // 3.0 Hz
  EXPECT_EQ(g[7], std::complex<double>(0, 0));                            // 3.5 Hz: above
  EXPECT_THROW((void)interpolate_response(f, std::vector<std::complex<double>>(2), 8, 0.5),
               std::invalid_argument);
}

TEST(Drive, SetpointsCarryEveryChannel) {
  const std::vector<double> a{1, 2}, v{3, 4}, d{5, 6}, dp{7, 8};
  const auto sp = make_fl_setpoints(a, v, d, dp);
  ASSERT_EQ(sp.size(), 2u);
  EXPECT_EQ(sp[1].a_ref_m_s2, 2);
  EXPECT_EQ(sp[1].v_ref_m_s, 4);
  EXPECT_EQ(sp[1].d_ref_m, 6);
  EXPECT_EQ(sp[1].dp_des_n_s, 8);
  EXPECT_THROW((void)make_fl_setpoints(a, v, d, std::vector<double>{1}), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::control

#include "engine/signal/response_spectrum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace shakelab::signal {
namespace {

constexpr double kPi = std::numbers::pi;

// Runs the recursion over a record and returns the relative displacement history.
std::vector<double> displacement_history(const std::vector<double>& a, double dt, double f,
                                         double z) {
  const SdofRecursion r(f, z, dt);
  std::vector<double> u(a.size(), 0.0);
  double x = 0, v = 0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    const double xn = r.a11 * x + r.a12 * v + r.b11 * a[i] + r.b12 * a[i + 1];
    v = r.a21 * x + r.a22 * v + r.b21 * a[i] + r.b22 * a[i + 1];
    x = xn;
    u[i + 1] = x;
  }
  return u;
}

// Step base acceleration A0 from rest: the textbook closed form (Chopra, Eq 4.3.2 with the
// force -m*A0): u(t) = -A0/w^2 (1 - e^{-z w t} (cos wd t + z/sqrt(1-z^2) sin wd t)). The input
// is constant, so the piecewise-linear recursion must be exact to rounding at any step.
TEST(ResponseSpectrum, StepResponseMatchesClosedFormToRounding) {
  const double A0 = 3.0, f = 2.0, z = 0.05;
  const double w = 2 * kPi * f, wd = w * std::sqrt(1 - z * z);
  for (double dt : {1e-4, 0.01, 0.2}) {  // 0.2 s is 0.4 of a period: still exact
    const std::size_t n = static_cast<std::size_t>(10.0 / dt) + 1;
    const std::vector<double> a(n, A0);
    const auto u = displacement_history(a, dt, f, z);
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * dt;
      const double exact =
          -A0 / (w * w) *
          (1 -
           std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
      worst = std::max(worst, std::fabs(u[i] - exact));
    }
    // Rounding only, accumulated over up to 1e5 steps.
    EXPECT_LT(worst, 1e-10 * A0 / (w * w)) << "dt " << dt;
  }
}

// Harmonic base acceleration A sin(W t): after the transient has died out, the response is
// the steady state u = -A/w^2 * sin(W t - phi) / sqrt((1-r^2)^2 + (2 z r)^2),
// tan(phi) = 2 z r / (1 - r^2). The piecewise-linear input differs from the sine by
// O((W dt)^2 / 12), which bounds the tolerance.
TEST(ResponseSpectrum, HarmonicSteadyStateMatchesClosedForm) {
  const double A = 2.0, f = 4.0, z = 0.05, dt = 1e-3;
  const double w = 2 * kPi * f;
  for (double forcing_hz : {1.0, 3.7, 4.0, 9.0}) {
    const double W = 2 * kPi * forcing_hz, r = W / w;
    const double T = 40.0;
    const std::size_t n = static_cast<std::size_t>(T / dt) + 1;
    std::vector<double> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = A * std::sin(W * static_cast<double>(i) * dt);
    const auto u = displacement_history(a, dt, f, z);
    const double h = 1.0 / std::sqrt((1 - r * r) * (1 - r * r) + (2 * z * r) * (2 * z * r));
    const double phi = std::atan2(2 * z * r, 1 - r * r);
    const double amp = A / (w * w) * h;
    double worst = 0;
    for (std::size_t i = n / 2; i < n; ++i) {  // 20 s = 80 / (z w): transient below 1e-30
      const double t = static_cast<double>(i) * dt;
      worst = std::max(worst, std::fabs(u[i] + amp * std::sin(W * t - phi)));
    }
    // The chord of a sine between samples departs from it by up to (W dt)^2 / 8 of its
    // amplitude; the response to that difference is of the same relative order.
    EXPECT_LT(worst, (W * dt) * (W * dt) / 8.0 * amp) << "forcing " << forcing_hz << " Hz";
  }
}

// At resonance the 5 %-damped pseudo-acceleration of a long sine is A / (2 z) = 10 A; far
// above the forcing (a stiff oscillator) it is the peak ground acceleration; far below, the
// oscillator stands still in space and w^2 * |u| is w^2 times the ground displacement.
TEST(ResponseSpectrum, SpectrumLimits) {
  const double A = 1.5, fs = 5.0, z = 0.05, dt = 1e-3, T = 30.0;
  const double W = 2 * kPi * fs;
  const std::size_t n = static_cast<std::size_t>(T / dt) + 1;
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) {
    // A 2 s ramp-in keeps the start-up transient out of the peaks.
    const double t = static_cast<double>(i) * dt;
    a[i] = A * std::min(1.0, t / 2.0) * std::sin(W * t);
  }
  const std::vector<double> f = {fs, 80.0};
  const auto sa = pseudo_accel_spectrum(a, dt, f, z);
  EXPECT_NEAR(sa[0], A / (2 * z), 0.01 * A / (2 * z));
  // Stiff: |u| w^2 -> A / (1 - r^2) with r = 5/80 (the quasi-static amplification).
  const double r = fs / 80.0;
  EXPECT_NEAR(sa[1], A / (1 - r * r), 0.01 * A);
}

TEST(ResponseSpectrum, FreeVibrationTailCatchesALatePeak) {
  // A short pulse excites a slow oscillator that peaks after the record has ended.
  const double dt = 1e-3;
  std::vector<double> a(101, 0.0);
  for (std::size_t i = 0; i <= 100; ++i) a[i] = std::sin(kPi * static_cast<double>(i) / 100.0);
  const double f = 0.5, z = 0.02;
  const auto without = sdof_peaks(a, dt, f, z, 0.0);
  const auto with = sdof_peaks(a, dt, f, z, 3.0);
  // Impulse I = 2*0.1/pi m/s gives a peak |u| ~ I / w for a pulse short against the period.
  const double I = 2 * 0.1 / kPi, w = 2 * kPi * f;
  EXPECT_GT(with.displacement_m, 3.0 * without.displacement_m);
  EXPECT_NEAR(with.displacement_m, I / w, 0.1 * I / w);
  EXPECT_NEAR(with.pseudo_accel_m_s2, w * w * with.displacement_m, 1e-12);
}

TEST(ResponseSpectrum, LogGridAndArguments) {
  const auto g = log_frequency_grid(1.0, 100.0, 3);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_DOUBLE_EQ(g[0], 1.0);
  EXPECT_NEAR(g[1], 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(g[2], 100.0);
  EXPECT_THROW(log_frequency_grid(0.0, 1.0, 3), std::invalid_argument);
  EXPECT_THROW(log_frequency_grid(2.0, 1.0, 3), std::invalid_argument);
  EXPECT_THROW(SdofRecursion(1.0, 1.0, 0.01), std::invalid_argument);
  EXPECT_THROW(SdofRecursion(-1.0, 0.05, 0.01), std::invalid_argument);
  EXPECT_THROW(SdofRecursion(1.0, 0.05, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::signal

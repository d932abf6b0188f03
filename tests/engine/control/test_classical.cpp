// The classical iteration on a small linear case: a "table" whose voltage->acceleration FRF is
// known (a velocity-gain valve with a first-order lag), identified with a 30 % gain and 20 deg
// phase error. With the sign d(n+1) = d(n) + k IF (a_ref - a(n)) the error contracts by
// |1 - k H IF| per iteration; with the paper's printed sign it grows.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/control/classical.hpp"

namespace shakelab::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 1e-3;
constexpr std::size_t kN = 4000;

std::complex<double> plant_h(double f) {  // (m/s^2)/V
  const std::complex<double> jw(0.0, 2 * kPi * f);
  return jw * 0.226 / (1.0 + jw * 0.01);
}

sysid::FrequencyResponse identified() {
  sysid::FrequencyResponse r;
  const std::complex<double> err = std::polar(1.3, 20.0 * kPi / 180.0);
  for (double f = 0.25; f <= 200.0; f += 0.25) {
    r.freq_hz.push_back(f);
    r.af.push_back(plant_h(f) * err);
    r.frf.push_back(r.af.back());
    r.inv.push_back(1.0 / r.af.back());
  }
  return r;
}

std::vector<double> run_plant(const std::vector<double>& u) {
  SpectralFilter f(kN, kDt, DriveConvolution::kCircular);
  std::vector<double> fr;
  std::vector<std::complex<double>> h;
  for (std::size_t k = 1; k <= kN / 2; ++k) {
    fr.push_back(k / (kN * kDt));
    h.push_back(plant_h(fr.back()));
  }
  f.set_response(fr, h);
  return f.apply(u);
}

std::vector<double> reference() {
  std::vector<double> a(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    const double t = i * kDt;
    a[i] = 5 * std::sin(2 * kPi * 3 * t) + 3 * std::sin(2 * kPi * 17.5 * t + 1) +
           2 * std::sin(2 * kPi * 60.25 * t + 2);
  }
  return a;
}

double rms_error(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / a.size());
}

TEST(Classical, IterationConverges) {
  const auto r = identified();
  const auto a_ref = reference();
  auto d = classical_initial_drive(a_ref, kDt, r);
  std::vector<double> err;
  for (int it = 1; it <= 5; ++it) {
    const auto a = run_plant(d);
    err.push_back(rms_error(a_ref, a));
    d = classical_next_drive(d, a_ref, a, 0.5, kDt, r);
  }
  // Per-bin contraction |1 - 0.5 / (1.3 e^{j20deg})| = 0.655: iteration 5 ~ 0.655^4 of iteration 1.
  const double c = std::abs(1.0 - 0.5 / std::polar(1.3, 20.0 * kPi / 180.0));
  EXPECT_NEAR(err[4] / err[0], std::pow(c, 4), 0.01);
  for (int i = 1; i < 5; ++i) EXPECT_LT(err[i], err[i - 1]);
}

TEST(Classical, PrintedSignDiverges) {
  const auto r = identified();
  const auto a_ref = reference();
  auto d = classical_initial_drive(a_ref, kDt, r);
  auto a = run_plant(d);
  const double e1 = rms_error(a_ref, a);
  // The paper's d(n+1) = d(n) + k IF (a(n) - a_ref), i.e. our function fed the swapped pair.
  d = classical_next_drive(d, a, a_ref, 0.5, kDt, r);
  a = run_plant(d);
  EXPECT_GT(rms_error(a_ref, a), e1);
}

TEST(Classical, RejectsBadGainAndLengths) {
  const auto r = identified();
  const std::vector<double> x(10, 0.0), y(9, 0.0);
  EXPECT_THROW((void)classical_next_drive(x, x, y, 0.5, kDt, r), std::invalid_argument);
  EXPECT_THROW((void)classical_next_drive(x, x, x, 2.5, kDt, r), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::control

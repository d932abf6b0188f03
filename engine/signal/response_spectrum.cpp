#include "engine/signal/response_spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace shakelab::signal {
namespace {

struct State {
  double u, v;
};

// Closed-form solution over one step of u'' + 2 z w u' + w^2 u = p(t), p linear from p0 to p1
// over dt, from (u0, v0). Particular solution u_p = (p0 + s t)/w^2 - 2 z s / w^3 with slope
// s = (p1 - p0)/dt; the homogeneous part is a damped oscillation fitted to the initial state.
State exact_step(double w, double z, double dt, State x0, double p0, double p1) {
  const double wd = w * std::sqrt(1.0 - z * z);
  const double s = (p1 - p0) / dt;
  const double w2 = w * w, w3 = w2 * w;
  const double c1 = x0.u - p0 / w2 + 2.0 * z * s / w3;
  const double c2 = (x0.v + z * w * c1 - s / w2) / wd;
  const double e = std::exp(-z * w * dt);
  const double co = std::cos(wd * dt), si = std::sin(wd * dt);
  State x1;
  x1.u = e * (c1 * co + c2 * si) + (p0 + s * dt) / w2 - 2.0 * z * s / w3;
  x1.v = e * ((-z * w * c1 + wd * c2) * co + (-wd * c1 - z * w * c2) * si) + s / w2;
  return x1;
}

void check_args(double freq_hz, double zeta, double dt_s) {
  if (!(freq_hz > 0.0) || !std::isfinite(freq_hz) || !(zeta >= 0.0 && zeta < 1.0) ||
      !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    std::ostringstream os;
    os << "SDOF oscillator: need freq_hz > 0, 0 <= zeta < 1, dt_s > 0; got " << freq_hz << ", "
       << zeta << ", " << dt_s;
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

SdofRecursion::SdofRecursion(double freq_hz, double zeta, double dt_s) {
  check_args(freq_hz, zeta, dt_s);
  const double w = 2.0 * std::numbers::pi * freq_hz;
  // The step is linear in (u0, v0, a0, a1): its columns are the responses to unit vectors.
  // The forcing is -a_g.
  const State su = exact_step(w, zeta, dt_s, {1, 0}, 0, 0);
  const State sv = exact_step(w, zeta, dt_s, {0, 1}, 0, 0);
  const State s0 = exact_step(w, zeta, dt_s, {0, 0}, -1, 0);
  const State s1 = exact_step(w, zeta, dt_s, {0, 0}, 0, -1);
  a11 = su.u, a21 = su.v, a12 = sv.u, a22 = sv.v;
  b11 = s0.u, b21 = s0.v, b12 = s1.u, b22 = s1.v;
}

SdofPeaks sdof_peaks(std::span<const double> accel, double dt_s, double freq_hz, double zeta,
                     double free_tail_s) {
  const SdofRecursion r(freq_hz, zeta, dt_s);
  const double w = 2.0 * std::numbers::pi * freq_hz;
  SdofPeaks p;
  double u = 0.0, v = 0.0;
  auto scan = [&] {
    p.displacement_m = std::max(p.displacement_m, std::fabs(u));
    p.velocity_m_s = std::max(p.velocity_m_s, std::fabs(v));
    p.absolute_accel_m_s2 =
        std::max(p.absolute_accel_m_s2, std::fabs(2.0 * zeta * w * v + w * w * u));
  };
  for (std::size_t i = 0; i + 1 < accel.size(); ++i) {
    const double un = r.a11 * u + r.a12 * v + r.b11 * accel[i] + r.b12 * accel[i + 1];
    const double vn = r.a21 * u + r.a22 * v + r.b21 * accel[i] + r.b22 * accel[i + 1];
    u = un;
    v = vn;
    scan();
  }
  // Free vibration after the record: the base is at rest (a_g = 0 from the last sample on,
  // after a linear ramp from the last sample to zero over one step).
  const double last = accel.empty() ? 0.0 : accel.back();
  const auto tail = static_cast<std::size_t>(std::ceil(std::max(0.0, free_tail_s) / dt_s));
  for (std::size_t k = 0; k < tail; ++k) {
    const double a0 = k == 0 ? last : 0.0;
    const double un = r.a11 * u + r.a12 * v + r.b11 * a0;
    const double vn = r.a21 * u + r.a22 * v + r.b21 * a0;
    u = un;
    v = vn;
    scan();
  }
  p.pseudo_accel_m_s2 = w * w * p.displacement_m;
  return p;
}

std::vector<double> log_frequency_grid(double f_lo_hz, double f_hi_hz, std::size_t points) {
  if (!(f_lo_hz > 0.0) || !(f_hi_hz > f_lo_hz) || !std::isfinite(f_hi_hz) || points < 2) {
    std::ostringstream os;
    os << "log_frequency_grid: need 0 < f_lo < f_hi and points >= 2; got " << f_lo_hz << ", "
       << f_hi_hz << ", " << points;
    throw std::invalid_argument(os.str());
  }
  std::vector<double> f(points);
  const double r = std::log(f_hi_hz / f_lo_hz) / static_cast<double>(points - 1);
  for (std::size_t i = 0; i < points; ++i) f[i] = f_lo_hz * std::exp(r * static_cast<double>(i));
  f.back() = f_hi_hz;
  return f;
}

std::vector<double> pseudo_accel_spectrum(std::span<const double> accel, double dt_s,
                                          std::span<const double> freq_hz, double zeta) {
  std::vector<double> sa(freq_hz.size(), 0.0);
  if (freq_hz.empty()) return sa;
  const double f_min = *std::min_element(freq_hz.begin(), freq_hz.end());
  const double tail = f_min > 0.0 ? 1.5 / f_min : 0.0;
  for (std::size_t i = 0; i < freq_hz.size(); ++i) {
    sa[i] = sdof_peaks(accel, dt_s, freq_hz[i], zeta, tail).pseudo_accel_m_s2;
  }
  return sa;
}

}  // namespace shakelab::signal

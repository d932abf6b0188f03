#include "engine/signal/conditioning.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/signal/response_spectrum.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::signal {
namespace {

template <typename... Args>
[[noreturn]] void fail(const char* where, Args&&... args) {
  std::ostringstream os;
  os << where << ": ";
  (os << ... << args);
  throw std::invalid_argument(os.str());
}

void check_dt(const char* where, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) fail(where, "dt_s must be > 0, got ", dt_s);
}

}  // namespace

RestIntegral integrate_from_rest(std::span<const double> accel, double dt_s) {
  check_dt("integrate_from_rest", dt_s);
  RestIntegral r;
  r.velocity.assign(accel.size(), 0.0);
  r.displacement.assign(accel.size(), 0.0);
  for (std::size_t i = 0; i + 1 < accel.size(); ++i) {
    const double a0 = accel[i], a1 = accel[i + 1];
    r.velocity[i + 1] = r.velocity[i] + 0.5 * (a0 + a1) * dt_s;
    r.displacement[i + 1] =
        r.displacement[i] + r.velocity[i] * dt_s + (2.0 * a0 + a1) * dt_s * dt_s / 6.0;
  }
  return r;
}

std::vector<double> remove_baseline(std::span<const double> accel, double dt_s, Baseline baseline) {
  check_dt("remove_baseline", dt_s);
  std::vector<double> out(accel.begin(), accel.end());
  if (baseline == Baseline::kNone || accel.size() < 8) return out;
  // Displacement drift modelled as sum c_k s^k, k = 2..2+order (s = t/T, from rest): its
  // second derivative is the polynomial baseline of the acceleration.
  const int terms = baseline == Baseline::kLinear ? 2 : 3;
  const std::size_t n = accel.size();
  const double T = static_cast<double>(n - 1) * dt_s;
  const RestIntegral m = integrate_from_rest(accel, dt_s);
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(terms, terms);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(terms);
  Eigen::VectorXd row(terms);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(n - 1);
    for (int k = 0; k < terms; ++k) row[k] = std::pow(s, k + 2);
    ata += row * row.transpose();
    atb += row * m.displacement[i];
  }
  const Eigen::VectorXd c = ata.ldlt().solve(atb);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(n - 1);
    double b = 0.0;
    for (int k = 0; k < terms; ++k) {
      const int p = k + 2;
      b += c[k] * p * (p - 1) * std::pow(s, p - 2);
    }
    out[i] -= b / (T * T);
  }
  return out;
}

Motion highpass_zero_phase(std::span<const double> accel, double dt_s, double corner_hz,
                           int order) {
  check_dt("highpass_zero_phase", dt_s);
  if (!(corner_hz > 0.0) || !(corner_hz < 0.5 / dt_s)) {
    fail("highpass_zero_phase", "corner_hz must be in (0, Nyquist ", 0.5 / dt_s, "), got ",
         corner_hz);
  }
  if (order < 1 || order > 16) fail("highpass_zero_phase", "order must be 1..16, got ", order);
  const std::size_t n = accel.size();
  Motion out;
  if (n == 0) return out;
  // The zero-phase response decays within a few orders of 1/corner each way; pad for three.
  const auto pad =
      static_cast<std::size_t>(std::ceil(3.0 * static_cast<double>(order) / (corner_hz * dt_s)));
  const std::size_t pad_side = std::max(pad, n / 2);
  const std::size_t nfft = next_fast_size(n + 2 * pad_side);
  RealFft fft(nfft);
  std::vector<double> buf(nfft, 0.0);
  std::copy(accel.begin(), accel.end(), buf.begin() + static_cast<std::ptrdiff_t>(pad_side));
  std::vector<std::complex<double>> spec(fft.bins()), vel(fft.bins()), dis(fft.bins());
  fft.forward(buf.data(), spec.data());
  const double df = 1.0 / (static_cast<double>(nfft) * dt_s);
  const std::complex<double> j(0.0, 1.0);
  spec[0] = vel[0] = dis[0] = 0.0;
  for (std::size_t k = 1; k < spec.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    const double r2n = std::pow(f / corner_hz, 2 * order);
    spec[k] *= r2n / (1.0 + r2n);
    const double w = 2.0 * std::numbers::pi * f;
    vel[k] = spec[k] / (j * w);
    dis[k] = -spec[k] / (w * w);
  }
  // The Nyquist line of an even transform is real: its velocity (imaginary) carries nothing.
  if (nfft % 2 == 0) vel.back() = 0.0;
  auto cut = [&](const std::vector<std::complex<double>>& s) {
    fft.inverse(s.data(), buf.data());
    const auto first = buf.begin() + static_cast<std::ptrdiff_t>(pad_side);
    return std::vector<double>(first, first + static_cast<std::ptrdiff_t>(n));
  };
  out.accel = cut(spec);
  out.velocity = cut(vel);
  out.displacement = cut(dis);
  return out;
}

TaperValue smoothstep5(double s) noexcept {
  if (s <= 0.0) return {0.0, 0.0, 0.0};
  if (s >= 1.0) return {1.0, 0.0, 0.0};
  const double s2 = s * s;
  return {s2 * s * (10.0 - 15.0 * s + 6.0 * s2), 30.0 * s2 * (1.0 - s) * (1.0 - s),
          60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)};
}

std::vector<double> rest_to_rest_taper(std::span<const double> accel, double dt_s, double taper_s) {
  check_dt("rest_to_rest_taper", dt_s);
  RestIntegral m = integrate_from_rest(accel, dt_s);
  Motion motion{std::vector<double>(accel.begin(), accel.end()), std::move(m.velocity),
                std::move(m.displacement)};
  return rest_to_rest_taper(motion, dt_s, taper_s);
}

std::vector<double> rest_to_rest_taper(const Motion& m, double dt_s, double taper_s) {
  check_dt("rest_to_rest_taper", dt_s);
  const auto& accel = m.accel;
  const std::size_t n = accel.size();
  if (m.velocity.size() != n || m.displacement.size() != n) {
    fail("rest_to_rest_taper", "velocity and displacement must have the acceleration's ", n,
         " samples");
  }
  const double duration = n > 0 ? static_cast<double>(n - 1) * dt_s : 0.0;
  if (!(taper_s > 0.0) || 2.0 * taper_s > duration + 1e-12) {
    fail("rest_to_rest_taper", "taper_s must be > 0 and at most half the record (", 0.5 * duration,
         " s), got ", taper_s);
  }
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    // Rising taper at the start, falling at the end (ds/dt = -1/taper there).
    const TaperValue up = smoothstep5(t / taper_s);
    const TaperValue dn = smoothstep5((duration - t) / taper_s);
    const double w = up.w * dn.w;
    const double w1 = (up.dw * dn.w - up.w * dn.dw) / taper_s;
    const double w2 = (up.d2w * dn.w - 2.0 * up.dw * dn.dw + up.w * dn.d2w) / (taper_s * taper_s);
    out[i] = w * accel[i] + 2.0 * w1 * m.velocity[i] + w2 * m.displacement[i];
  }
  // (w d)'' sampled and integrated again differs from w d by O(dt^2) (1-2 % of the peak at a
  // record's 0.02 s): remove what is left at the end with two smooth pulses inside the last
  // taper, solved so that the discrete integral ends exactly at rest.
  const auto first = static_cast<std::size_t>(std::ceil((duration - taper_s) / dt_s));
  if (first + 4 < n) {
    const RestIntegral r = integrate_from_rest(out, dt_s);
    std::vector<double> g1(n, 0.0), g2(n, 0.0);
    const double span = static_cast<double>(n - 1 - first);
    for (std::size_t i = first; i < n; ++i) {
      const double s = static_cast<double>(i - first) / span;
      const double b = std::sin(std::numbers::pi * s);
      g1[i] = b * b;
      g2[i] = b * b * std::cos(std::numbers::pi * s);
    }
    const RestIntegral r1 = integrate_from_rest(g1, dt_s), r2 = integrate_from_rest(g2, dt_s);
    const double m11 = r1.velocity.back(), m12 = r2.velocity.back();
    const double m21 = r1.displacement.back(), m22 = r2.displacement.back();
    const double det = m11 * m22 - m12 * m21;
    if (std::fabs(det) > 0.0) {
      const double rv = r.velocity.back(), rd = r.displacement.back();
      const double c1 = (rv * m22 - m12 * rd) / det, c2 = (m11 * rd - m21 * rv) / det;
      for (std::size_t i = first; i < n; ++i) out[i] -= c1 * g1[i] + c2 * g2[i];
    }
  }
  return out;
}

EndMotion end_motion(std::span<const double> accel, double dt_s) {
  const RestIntegral m = integrate_from_rest(accel, dt_s);
  EndMotion e;
  if (accel.empty()) return e;
  const double pv = peak_abs(m.velocity), pd = peak_abs(m.displacement);
  if (pv > 0.0) e.velocity_rel = std::fabs(m.velocity.back()) / pv;
  if (pd > 0.0) e.displacement_rel = std::fabs(m.displacement.back()) / pd;
  return e;
}

std::vector<double> condition_record(std::span<const double> accel, double dt_s,
                                     const ConditioningOptions& o) {
  std::vector<double> a = remove_baseline(accel, dt_s, o.baseline);
  if (!o.highpass_hz) return o.taper_s > 0.0 ? rest_to_rest_taper(a, dt_s, o.taper_s) : a;
  Motion m = highpass_zero_phase(a, dt_s, *o.highpass_hz, o.highpass_order);
  // Without a taper the filtered record keeps the motion the filter spread beyond its ends;
  // with one, the taper brings that motion to rest inside the record.
  return o.taper_s > 0.0 ? rest_to_rest_taper(m, dt_s, o.taper_s) : std::move(m.accel);
}

MotionPeaks motion_peaks(std::span<const double> accel, double dt_s) {
  const RestIntegral m = integrate_from_rest(accel, dt_s);
  return {peak_abs(m.displacement), peak_abs(m.velocity)};
}

AutoCorner choose_highpass(std::span<const double> accel, double dt_s,
                           const ConditioningOptions& options, const TableEnvelope& env) {
  if (!(env.min_corner_hz > 0.0) || !(env.max_corner_hz > env.min_corner_hz) ||
      !(env.margin > 0.0 && env.margin <= 1.0) || !(env.max_displacement_m > 0.0) ||
      !(env.max_velocity_m_s > 0.0)) {
    fail("choose_highpass",
         "need 0 < min_corner < max_corner, 0 < margin <= 1 and positive "
         "limits");
  }
  AutoCorner out;
  ConditioningOptions o = options;
  auto fits = [&](double fc, MotionPeaks& p) {
    o.highpass_hz = fc;
    p = motion_peaks(condition_record(accel, dt_s, o), dt_s);
    ++out.evaluations;
    return p.displacement_m <= env.margin * env.max_displacement_m &&
           p.velocity_m_s <= env.margin * env.max_velocity_m_s;
  };
  MotionPeaks p_hi, p_lo;
  double hi = std::min(env.max_corner_hz, 0.45 / dt_s);
  if (!fits(hi, p_hi)) {
    out.corner_hz = hi;
    out.peaks = p_hi;
    return out;
  }
  out.feasible = true;
  double lo = env.min_corner_hz;
  if (fits(lo, p_lo)) {
    out.corner_hz = lo;
    out.peaks = p_lo;
    return out;
  }
  while (hi / lo > 1.005) {
    const double mid = std::sqrt(lo * hi);
    MotionPeaks p;
    if (fits(mid, p)) {
      hi = mid;
      p_hi = p;
    } else {
      lo = mid;
    }
  }
  out.corner_hz = hi;
  out.peaks = p_hi;
  return out;
}

ConditioningCost conditioning_cost(std::span<const double> original,
                                   std::span<const double> conditioned, double dt_s, double f_lo_hz,
                                   double f_hi_hz) {
  ConditioningCost c;
  const double r0 = rms(original);
  if (r0 > 0.0) {
    c.rms_accel_change_rel = rms(conditioned) / r0 - 1.0;
    c.accel_difference_rms_rel = rms_difference(original, conditioned) / r0;
  }
  if (!(f_lo_hz > 0.0) || !(f_hi_hz > f_lo_hz)) return c;
  const auto f = log_frequency_grid(f_lo_hz, f_hi_hz, 40);
  const auto so = pseudo_accel_spectrum(original, dt_s, f, 0.05);
  const auto sc = pseudo_accel_spectrum(conditioned, dt_s, f, 0.05);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!(so[i] > 0.0)) continue;
    const double d = std::fabs(sc[i] / so[i] - 1.0);
    if (d > c.spectrum_change_max_rel) {
      c.spectrum_change_max_rel = d;
      c.spectrum_change_at_hz = f[i];
    }
  }
  return c;
}

}  // namespace shakelab::signal

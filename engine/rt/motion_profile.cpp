#include "engine/rt/motion_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shakelab::rt {

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

double cosine_ramp_s(double a0_m_s2, double a1_m_s2, double jerk_m_s3) noexcept {
  if (!(jerk_m_s3 > 0.0)) return 0.0;
  return kPi * std::abs(a1_m_s2 - a0_m_s2) / (2.0 * jerk_m_s3);
}

void MotionProfile::reset(double x0_m, double v0_m_s) noexcept {
  count_ = 0;
  starts_[0] = MotionPoint{x0_m, v0_m_s, 0.0, 0.0};
  t0_[0] = 0.0;
}

bool MotionProfile::append(double duration_s, double a0_m_s2, double a1_m_s2) noexcept {
  if (count_ >= kMaxSegments || !std::isfinite(duration_s) || duration_s < 0.0 ||
      !std::isfinite(a0_m_s2) || !std::isfinite(a1_m_s2)) {
    return false;
  }
  seg_[count_] = Segment{duration_s, a0_m_s2, a1_m_s2};
  if (count_ == 0) starts_[0].a_m_s2 = a0_m_s2;
  MotionPoint e = eval(count_, duration_s);
  ++count_;
  e.j_m_s3 = e.s_m_s4 = 0.0;
  starts_[count_] = e;
  t0_[count_] = t0_[count_ - 1] + duration_s;
  return true;
}

bool MotionProfile::extend(const MotionProfile& next) noexcept {
  if (count_ + next.count_ > kMaxSegments) return false;
  for (std::size_t i = 0; i < next.count_; ++i) {
    append(next.seg_[i].duration_s, next.seg_[i].a0, next.seg_[i].a1);
  }
  return true;
}

MotionPoint MotionProfile::eval(std::size_t i, double tau) const noexcept {
  const Segment& s = seg_[i];
  const MotionPoint& p = starts_[i];
  const double d = s.a1 - s.a0;
  const double T = s.duration_s;
  MotionPoint out;
  if (T <= 0.0 || d == 0.0) {
    out.a_m_s2 = s.a0;
    out.v_m_s = p.v_m_s + s.a0 * tau;
    out.x_m = p.x_m + p.v_m_s * tau + 0.5 * s.a0 * tau * tau;
    return out;
  }
  // Raised cosine: integrate a(t) = a0 + d (1 - cos(w t)) / 2 twice, w = pi / T.
  const double w = kPi / T;
  const double c = std::cos(w * tau);
  const double sn = std::sin(w * tau);
  out.a_m_s2 = s.a0 + 0.5 * d * (1.0 - c);
  out.j_m_s3 = 0.5 * d * w * sn;
  out.s_m_s4 = 0.5 * d * w * w * c;
  out.v_m_s = p.v_m_s + s.a0 * tau + 0.5 * d * (tau - sn / w);
  out.x_m = p.x_m + p.v_m_s * tau + 0.5 * s.a0 * tau * tau +
            0.5 * d * (0.5 * tau * tau - (1.0 - c) / (w * w));
  return out;
}

MotionPoint MotionProfile::at(double t_s) const noexcept {
  if (count_ == 0 || !(t_s > 0.0)) {
    MotionPoint p = starts_[0];
    p.j_m_s3 = p.s_m_s4 = 0.0;
    if (count_ == 0) p.a_m_s2 = 0.0;
    return p;
  }
  if (t_s >= t0_[count_]) {
    MotionPoint p = starts_[count_];
    const double dt = t_s - t0_[count_];
    p.x_m += p.v_m_s * dt + 0.5 * p.a_m_s2 * dt * dt;
    p.v_m_s += p.a_m_s2 * dt;
    p.j_m_s3 = p.s_m_s4 = 0.0;
    return p;
  }
  // Few segments: a linear scan beats a search.
  std::size_t i = 0;
  while (i + 1 < count_ && t_s >= t0_[i + 1]) ++i;
  return eval(i, t_s - t0_[i]);
}

double MotionProfile::peak_accel_m_s2() const noexcept {
  double a = std::abs(starts_[0].a_m_s2);
  for (std::size_t i = 0; i < count_; ++i) {
    a = std::max({a, std::abs(seg_[i].a0), std::abs(seg_[i].a1)});
  }
  return a;
}

double MotionProfile::peak_jerk_m_s3() const noexcept {
  double j = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    if (seg_[i].duration_s > 0.0) {
      j = std::max(j, kPi * std::abs(seg_[i].a1 - seg_[i].a0) / (2.0 * seg_[i].duration_s));
    }
  }
  return j;
}

void MotionProfile::displacement_range(double& lo_m, double& hi_m) const noexcept {
  lo_m = hi_m = starts_[0].x_m;
  auto take = [&](double x) {
    lo_m = std::min(lo_m, x);
    hi_m = std::max(hi_m, x);
  };
  for (std::size_t i = 0; i < count_; ++i) {
    take(starts_[i + 1].x_m);
    const Segment& s = seg_[i];
    if (s.duration_s <= 0.0) continue;
    // The velocity is monotone between the zeros of a, and a is monotone along a segment, so
    // it has at most one zero inside: split there and look for a velocity zero in each part.
    double cuts[3] = {0.0, s.duration_s, s.duration_s};
    int parts = 1;
    const double d = s.a1 - s.a0;
    if (d != 0.0 && s.a0 * s.a1 < 0.0) {
      const double c = std::clamp(1.0 + 2.0 * s.a0 / d, -1.0, 1.0);
      cuts[1] = s.duration_s / kPi * std::acos(c);
      parts = 2;
    }
    for (int k = 0; k < parts; ++k) {
      double t_lo = cuts[k], t_hi = cuts[k + 1];
      double v_lo = eval(i, t_lo).v_m_s, v_hi = eval(i, t_hi).v_m_s;
      // A profile that ends at rest ends at v ~ 1e-17: that end is already counted.
      if (std::abs(v_lo) <= 1e-12 || std::abs(v_hi) <= 1e-12 || (v_lo > 0.0) == (v_hi > 0.0)) {
        continue;
      }
      for (int it = 0; it < 60 && t_hi - t_lo > 1e-12; ++it) {
        const double tm = 0.5 * (t_lo + t_hi);
        const double vm = eval(i, tm).v_m_s;
        if ((vm > 0.0) == (v_lo > 0.0)) {
          t_lo = tm;
          v_lo = vm;
        } else {
          t_hi = tm;
        }
      }
      take(eval(i, 0.5 * (t_lo + t_hi)).x_m);
    }
  }
}

}  // namespace shakelab::rt

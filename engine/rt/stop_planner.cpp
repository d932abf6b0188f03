#include "engine/rt/stop_planner.hpp"

#include "engine/enum_tables.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shakelab::rt {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kBisections = 24;  // to 6e-8 of the bracket: far below any physical meaning

bool fits(const MotionProfile& p, const StrokeBounds& b) noexcept {
  double lo = 0.0, hi = 0.0;
  p.displacement_range(lo, hi);
  return b.contain(lo, hi);
}

}  // namespace

const char* to_string(StopFit f) noexcept { return enum_name(f); }

MotionProfile stop_profile(double x0_m, double v0_m_s, double a0_m_s2, double accel_m_s2,
                           double jerk_m_s3) noexcept {
  MotionProfile p;
  p.reset(x0_m, v0_m_s);
  if (!(accel_m_s2 > 0.0) || !(jerk_m_s3 > 0.0) || !std::isfinite(v0_m_s) ||
      !std::isfinite(a0_m_s2)) {
    return p;
  }
  const double J = jerk_m_s3;
  // Velocity left once a0 is ramped straight to 0: its sign says which way to decelerate.
  const double v_free = v0_m_s + 0.5 * a0_m_s2 * cosine_ramp_s(a0_m_s2, 0.0, J);
  if (std::abs(v_free) <= 1e-12) {
    p.append(cosine_ramp_s(a0_m_s2, 0.0, J), a0_m_s2, 0.0);
    return p;
  }
  const double s = v_free > 0.0 ? 1.0 : -1.0;
  // Velocity still to remove (in the direction of motion) after the two ramps through -s*Ap:
  // g falls with Ap where Ap exceeds the deceleration already present and is constant below.
  auto remaining = [&](double ap_mag) {
    const double ap = -s * ap_mag;
    return s * (v0_m_s + 0.5 * (a0_m_s2 + ap) * cosine_ramp_s(a0_m_s2, ap, J) +
                0.5 * ap * cosine_ramp_s(ap, 0.0, J));
  };
  double ap_mag = accel_m_s2;
  double hold_s = 0.0;
  const double g = remaining(ap_mag);
  if (g >= 0.0) {
    hold_s = g / ap_mag;
  } else {
    // Triangular: the change is too small to reach A; the peak where g(Ap) = 0.
    double lo = 0.0, hi = ap_mag;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (remaining(mid) > 0.0 ? lo : hi) = mid;
    }
    ap_mag = 0.5 * (lo + hi);
  }
  const double ap = -s * ap_mag;
  p.append(cosine_ramp_s(a0_m_s2, ap, J), a0_m_s2, ap);
  p.append(hold_s, ap, ap);
  p.append(cosine_ramp_s(ap, 0.0, J), ap, 0.0);
  return p;
}

double stop_distance_m(double v0_m_s, double accel_m_s2, double jerk_m_s3) noexcept {
  const double v = std::abs(v0_m_s);
  if (v == 0.0) return 0.0;
  const double a_tri = std::sqrt(2.0 * jerk_m_s3 * v / kPi);
  const double a = std::min(accel_m_s2, a_tri);
  return 0.5 * v * (v / a + kPi * a / (2.0 * jerk_m_s3));
}

StopPlan plan_stop(double x0_m, double v0_m_s, double a0_m_s2, const StopLimits& limits,
                   const StrokeBounds& preferred, const StrokeBounds& hard,
                   bool position_known) noexcept {
  StopPlan plan;
  const double a_lim = limits.accel_limit_m_s2;
  const double J = limits.jerk_m_s3;
  auto make = [&](double a, double j) { return stop_profile(x0_m, v0_m_s, a0_m_s2, a, j); };
  auto finish = [&](MotionProfile p, StopFit fit) {
    plan.profile = p;
    plan.peak_decel_m_s2 = p.peak_accel_m_s2();
    plan.fit = fit;
    return plan;
  };
  if (!position_known) return finish(make(a_lim, J), StopFit::kPositionBlind);

  // Smallest value in [lo, hi] for which profile_of(value) fits b (it fits at hi).
  auto smallest = [&](double lo, double hi, const StrokeBounds& b, auto profile_of) {
    MotionProfile p = profile_of(lo);
    if (fits(p, b)) return p;
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      (fits(profile_of(mid), b) ? hi : lo) = mid;
    }
    return profile_of(hi);
  };
  const double a_floor = std::min(limits.accel_min_m_s2, a_lim);
  const double j_max = std::max(limits.jerk_max_m_s3, J);
  const double a_max = std::max(limits.accel_max_m_s2, a_lim);
  const auto at_jerk_limit = [&](double a) { return make(a, J); };
  const auto at_accel_limit = [&](double j) { return make(a_lim, j); };
  const auto at_jerk_max = [&](double a) { return make(a, j_max); };
  if (fits(make(a_lim, J), preferred)) {
    return finish(smallest(a_floor, a_lim, preferred, at_jerk_limit), StopFit::kPreferred);
  }
  if (fits(make(a_lim, J), hard)) {
    return finish(smallest(a_floor, a_lim, hard, at_jerk_limit), StopFit::kHard);
  }
  if (fits(make(a_lim, j_max), hard)) {
    return finish(smallest(J, j_max, hard, at_accel_limit), StopFit::kJerkRaised);
  }
  if (fits(make(a_max, j_max), hard)) {
    return finish(smallest(a_lim, a_max, hard, at_jerk_max), StopFit::kAboveLimit);
  }
  return finish(make(a_max, j_max), StopFit::kCannotFit);
}

MotionProfile plan_move(double x0_m, double x1_m, double v_max_m_s, double a_max_m_s2,
                        double jerk_m_s3) noexcept {
  MotionProfile p;
  p.reset(x0_m, 0.0);
  const double d = std::abs(x1_m - x0_m);
  if (!(d > 0.0) || !(v_max_m_s > 0.0) || !(a_max_m_s2 > 0.0) || !(jerk_m_s3 > 0.0)) return p;
  const double s = x1_m > x0_m ? 1.0 : -1.0;
  const double J = jerk_m_s3;
  // A velocity change 0 -> vp is a stop run backwards: same peak, same duration, same distance.
  auto peak_of = [&](double vp) { return std::min(a_max_m_s2, std::sqrt(2.0 * J * vp / kPi)); };
  auto accel_distance = [&](double vp) { return stop_distance_m(vp, a_max_m_s2, J); };
  double vp = v_max_m_s;
  if (2.0 * accel_distance(vp) > d) {
    double lo = 0.0, hi = vp;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (2.0 * accel_distance(mid) > d ? hi : lo) = mid;
    }
    vp = lo;
  }
  const double ap = peak_of(vp);
  const double ramp_s = cosine_ramp_s(0.0, ap, J);
  const double hold_s = std::max(vp / ap - ramp_s, 0.0);
  const double coast_s = std::max((d - 2.0 * accel_distance(vp)) / vp, 0.0);
  p.append(ramp_s, 0.0, s * ap);
  p.append(hold_s, s * ap, s * ap);
  p.append(ramp_s, s * ap, 0.0);
  p.append(coast_s, 0.0, 0.0);
  p.append(ramp_s, 0.0, -s * ap);
  p.append(hold_s, -s * ap, -s * ap);
  p.append(ramp_s, -s * ap, 0.0);
  return p;
}

MotionProfile plan_return(double x0_m, double v0_m_s, double x1_m, double v_max_m_s,
                          double a_max_m_s2, double jerk_m_s3) noexcept {
  MotionProfile p = stop_profile(x0_m, v0_m_s, 0.0, a_max_m_s2, jerk_m_s3);
  p.extend(plan_move(p.end().x_m, x1_m, v_max_m_s, a_max_m_s2, jerk_m_s3));
  return p;
}

}  // namespace shakelab::rt

// The motion profile and the stop planner against closed-form results: raised-cosine ramps
// integrated by hand, the stop distance D(A) = (v0/2)(v0/A + pi A/(2J)), the smallest A that
// fits a given stroke (a quadratic), the triangular limit, and numerical differentiation of
// the profile for its own consistency.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/rt/stop_planner.hpp"

namespace shakelab::rt {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(MotionProfile, RaisedCosineRampIntegratesInClosedForm) {
  MotionProfile p;
  p.reset(0.1, 0.2);
  ASSERT_TRUE(p.append(0.05, 0.0, -4.0));
  const double T = 0.05;
  // v(T) = v0 + (a0 + a1) T / 2; x(T) = x0 + v0 T + d (T^2/4 - T^2/pi^2) with d = a1 - a0.
  EXPECT_NEAR(p.end().v_m_s, 0.2 - 2.0 * T, 1e-15);
  EXPECT_NEAR(p.end().x_m, 0.1 + 0.2 * T - 4.0 * (T * T / 4 - T * T / (kPi * kPi)), 1e-15);
  EXPECT_NEAR(p.at(T / 2).a_m_s2, -2.0, 1e-14);
  EXPECT_NEAR(p.at(T / 2).j_m_s3, -4.0 * kPi / (2 * T), 1e-9) << "peak jerk at mid-ramp";
  EXPECT_NEAR(p.peak_jerk_m_s3(), 4.0 * kPi / (2 * T), 1e-9);
  EXPECT_DOUBLE_EQ(p.at(0.0).a_m_s2, 0.0);
  EXPECT_DOUBLE_EQ(p.at(T).a_m_s2, -4.0);
}

TEST(MotionProfile, StatesAreDerivativesOfEachOther) {
  MotionProfile p;
  p.reset(0.0, 0.3);
  p.append(0.02, 1.0, -3.0);
  p.append(0.04, -3.0, -3.0);
  p.append(0.03, -3.0, 0.0);
  const double h = 1e-6;
  for (double t = 0.001; t < p.duration_s(); t += 0.0037) {
    const MotionPoint m = p.at(t), a = p.at(t - h), b = p.at(t + h);
    EXPECT_NEAR((b.x_m - a.x_m) / (2 * h), m.v_m_s, 1e-8) << t;
    EXPECT_NEAR((b.v_m_s - a.v_m_s) / (2 * h), m.a_m_s2, 1e-6) << t;
    EXPECT_NEAR((b.a_m_s2 - a.a_m_s2) / (2 * h), m.j_m_s3, 1e-3) << t;
  }
  // Continuous across segment boundaries; after the end it carries on at its final state.
  EXPECT_NEAR(p.at(0.02 - 1e-12).a_m_s2, p.at(0.02 + 1e-12).a_m_s2, 1e-9);
  const MotionPoint e = p.end();
  EXPECT_NEAR(p.at(p.duration_s() + 0.5).x_m, e.x_m + 0.5 * e.v_m_s, 1e-12);
  EXPECT_EQ(p.at(p.duration_s() + 0.5).a_m_s2, 0.0);
}

TEST(MotionProfile, DisplacementRangeFindsAReversalInsideASegment) {
  // Moving +0.1 m/s, decelerating at 10 m/s^2 held: v reaches 0 at 10 ms, x peaks at
  // v0^2/(2a) = 0.5 mm, then the table moves back.
  MotionProfile p;
  p.reset(0.0, 0.1);
  p.append(0.03, -10.0, -10.0);
  double lo = 0, hi = 0;
  p.displacement_range(lo, hi);
  EXPECT_NEAR(hi, 0.1 * 0.1 / 20.0, 1e-12);
  EXPECT_NEAR(lo, p.end().x_m, 1e-15);
  EXPECT_LT(lo, 0.0);
}

TEST(MotionProfile, RefusesBadSegmentsAndOverflow) {
  MotionProfile p;
  p.reset(0, 0);
  EXPECT_FALSE(p.append(-1.0, 0, 0));
  EXPECT_FALSE(p.append(NAN, 0, 0));
  for (std::size_t i = 0; i < MotionProfile::kMaxSegments; ++i) ASSERT_TRUE(p.append(0.1, 0, 0));
  EXPECT_FALSE(p.append(0.1, 0, 0));
}

TEST(StopProfile, FromRestAccelerationMatchesTheAnalyticalDistanceAndDuration) {
  const double v0 = 0.17, A = 3.0, J = 500.0;
  const MotionProfile p = stop_profile(0.14, v0, 0.0, A, J);
  const double tr = kPi * A / (2 * J);
  EXPECT_NEAR(p.duration_s(), v0 / A + tr, 1e-12);
  EXPECT_NEAR(p.end().x_m - 0.14, 0.5 * v0 * (v0 / A + tr), 1e-12);
  EXPECT_NEAR(stop_distance_m(v0, A, J), 0.5 * v0 * (v0 / A + tr), 1e-15);
  EXPECT_NEAR(p.end().v_m_s, 0.0, 1e-14);
  EXPECT_DOUBLE_EQ(p.end().a_m_s2, 0.0);
  EXPECT_NEAR(p.peak_accel_m_s2(), A, 1e-12);
  EXPECT_LE(p.peak_jerk_m_s3(), J * (1 + 1e-12));
}

TEST(StopProfile, SmallChangeIsTriangularAtTheAnalyticalPeak) {
  // A* = sqrt(2 J v0 / pi): 0.02 m/s with J = 500 gives 2.52 m/s^2 < A = 5.
  const double v0 = -0.02, J = 500.0;
  const MotionProfile p = stop_profile(0.0, v0, 0.0, 5.0, J);
  const double a_star = std::sqrt(2 * J * 0.02 / kPi);
  EXPECT_NEAR(p.peak_accel_m_s2(), a_star, 1e-9);
  EXPECT_NEAR(p.duration_s(), kPi * a_star / J, 1e-9);
  EXPECT_NEAR(p.end().v_m_s, 0.0, 1e-12);
  EXPECT_NEAR(p.end().x_m, -stop_distance_m(v0, 5.0, J), 1e-12);
  EXPECT_GT(p.at(0.001).a_m_s2, 0.0) << "decelerates against the motion";
}

TEST(StopProfile, StartsFromTheAccelerationPresentAtTheTrip) {
  // Accelerating outward at 4 m/s^2 at 0.1 m/s: the velocity still rises during the first
  // ramp (4 -> -5 over T1 = 9 pi / (2 J)) until a = 0 at t* = (T1/pi) acos(1/9), then falls
  // to zero; a(0) = 4 exactly, a continuous, v ends at 0.
  const double J = 500.0;
  const MotionProfile p = stop_profile(0.0, 0.1, 4.0, 5.0, J);
  EXPECT_DOUBLE_EQ(p.at(0.0).a_m_s2, 4.0);
  EXPECT_NEAR(p.end().v_m_s, 0.0, 1e-12);
  double vmax = 0;
  for (double t = 0; t < p.duration_s(); t += 1e-4) vmax = std::max(vmax, p.at(t).v_m_s);
  const double T1 = 9.0 * kPi / (2 * J), ts = T1 / kPi * std::acos(1.0 / 9.0);
  const double v_at_ts = 0.1 + 4.0 * ts - 4.5 * (ts - T1 / kPi * std::sin(kPi * ts / T1));
  EXPECT_NEAR(vmax, v_at_ts, 1e-6) << "sampled every 0.1 ms";
  EXPECT_NEAR(p.peak_accel_m_s2(), 5.0, 1e-12);
  EXPECT_LE(p.peak_jerk_m_s3(), J * (1 + 1e-12));
}

TEST(PlanStop, SmallestDecelerationThatFitsIsTheQuadraticsRoot) {
  // From rest acceleration, D(A) = d  <=>  (pi v0 / (4 J)) A^2 - d A + v0^2 / 2 = 0.
  const double v0 = 0.17, J = 500.0, d = 0.005;
  StopLimits lim;
  lim.accel_min_m_s2 = 0.1;
  lim.jerk_m_s3 = J;
  const StrokeBounds hard{-0.145, 0.14 + d};
  const StopPlan plan = plan_stop(0.14, v0, 0.0, lim, StrokeBounds{-0.14, 0.14}, hard);
  const double qa = kPi * v0 / (4 * J), qb = -d, qc = v0 * v0 / 2;
  const double a_root = (-qb - std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  EXPECT_EQ(plan.fit, StopFit::kHard) << "the preferred bound is behind the start";
  EXPECT_NEAR(plan.peak_decel_m_s2, a_root, 1e-6);
  EXPECT_LT(plan.peak_decel_m_s2, lim.accel_limit_m_s2);
  double lo = 0, hi = 0;
  plan.profile.displacement_range(lo, hi);
  EXPECT_LE(hi, hard.hi_m + 1e-12);
  EXPECT_GT(hi, hard.hi_m - 1e-7) << "smallest: uses the whole room";
}

TEST(PlanStop, NeverGentlerThanTheFloorNorHarderThanNeeded) {
  StopLimits lim;  // floor 1, limit 5
  const StrokeBounds wide{-0.14, 0.14};
  // 0.3 m/s at centre: the stroke would allow 0.33 m/s^2; the floor gives 1.
  StopPlan p = plan_stop(0.0, 0.3, 0.0, lim, wide, wide);
  EXPECT_EQ(p.fit, StopFit::kPreferred);
  EXPECT_NEAR(p.peak_decel_m_s2, 1.0, 1e-12);
  // 0.5 m/s at 0.11 m towards +: needs about 0.25/(2*0.03) = 4.2 + ramps.
  p = plan_stop(0.11, 0.5, 0.0, lim, wide, StrokeBounds{-0.1442, 0.1442});
  EXPECT_EQ(p.fit, StopFit::kPreferred);
  EXPECT_GT(p.peak_decel_m_s2, 0.25 / 0.06);
  EXPECT_LT(p.peak_decel_m_s2, 5.0);
  EXPECT_NEAR(stop_distance_m(0.5, p.peak_decel_m_s2, lim.jerk_m_s3), 0.03, 1e-8);
}

TEST(PlanStop, RaisesTheJerkThenTheDecelerationOnlyWhenPhysicsLeavesNoChoice) {
  StopLimits lim;  // limit 5 m/s^2 at 500 m/s^3; up to 30 m/s^2 at 1e4 m/s^3
  const StrokeBounds pref{-0.14, 0.14}, hard{-0.1442, 0.1442};
  // 0.17 m/s at 0.14 m with 4.2 mm left: 5 m/s^2 needs ramps shorter than 500 m/s^3 gives
  // (D(5, 500) = 4.4 mm), so the jerk is raised and the deceleration stays at the limit.
  StopPlan p = plan_stop(0.14, 0.17, 0.0, lim, pref, hard);
  EXPECT_EQ(p.fit, StopFit::kJerkRaised);
  EXPECT_FALSE(p.above_limit());
  EXPECT_NEAR(p.peak_decel_m_s2, 5.0, 1e-12);
  EXPECT_GT(p.profile.peak_jerk_m_s3(), lim.jerk_m_s3);
  EXPECT_NEAR(p.profile.end().x_m, 0.1442, 1e-7);
  // 0.3 m/s there: D(5, 1e4) = 9.1 mm; about 11 m/s^2 is the least that keeps it inside.
  p = plan_stop(0.14, 0.3, 0.0, lim, pref, hard);
  EXPECT_EQ(p.fit, StopFit::kAboveLimit);
  EXPECT_TRUE(p.above_limit());
  EXPECT_GT(p.peak_decel_m_s2, 0.3 * 0.3 / (2 * 0.0042));
  EXPECT_LT(p.peak_decel_m_s2, 12.0);
  EXPECT_NEAR(p.profile.end().x_m, 0.1442, 1e-7);
  EXPECT_NEAR(stop_distance_m(0.3, p.peak_decel_m_s2, lim.jerk_max_m_s3), 0.0042, 1e-8);
  // 0.47 m/s (the FL run without TVC at its 0.14 m trip): nothing keeps it off the margin.
  p = plan_stop(0.14, 0.47, 0.0, lim, pref, hard);
  EXPECT_EQ(p.fit, StopFit::kCannotFit);
  EXPECT_NEAR(p.peak_decel_m_s2, lim.accel_max_m_s2, 1e-12);
  // Moving towards centre near the end: plenty of room, floor deceleration.
  p = plan_stop(0.141, -0.3, 0.0, lim, pref, hard);
  EXPECT_EQ(p.fit, StopFit::kHard) << "starts outside the preferred bound";
  EXPECT_NEAR(p.peak_decel_m_s2, 1.0, 1e-12);
  EXPECT_LT(p.profile.end().x_m, 0.14);
}

TEST(PlanStop, BothEndsAreSymmetric) {
  StopLimits lim;
  const StrokeBounds pref{-0.14, 0.14}, hard{-0.1442, 0.1442};
  const StopPlan a = plan_stop(0.12, 0.4, 0.0, lim, pref, hard);
  const StopPlan b = plan_stop(-0.12, -0.4, 0.0, lim, pref, hard);
  EXPECT_NEAR(a.peak_decel_m_s2, b.peak_decel_m_s2, 1e-12);
  EXPECT_NEAR(a.profile.end().x_m, -b.profile.end().x_m, 1e-12);
  EXPECT_EQ(a.fit, b.fit);
}

TEST(PlanStop, BlindToPositionPlansAtTheLimit) {
  StopLimits lim;
  const StopPlan p = plan_stop(0.0, 0.4, 0.0, lim, {}, {}, /*position_known=*/false);
  EXPECT_EQ(p.fit, StopFit::kPositionBlind);
  EXPECT_NEAR(p.peak_decel_m_s2, 5.0, 1e-12);
}

TEST(PlanMove, RestToRestWithinItsLimits) {
  const double J = 100.0, vmax = 0.05, amax = 0.5;
  const MotionProfile p = plan_move(0.143, 0.0, vmax, amax, J);
  EXPECT_NEAR(p.end().x_m, 0.0, 1e-12);
  EXPECT_NEAR(p.end().v_m_s, 0.0, 1e-12);
  EXPECT_NEAR(p.peak_accel_m_s2(), amax, 1e-12);
  EXPECT_LE(p.peak_jerk_m_s3(), J * (1 + 1e-12));
  double vpeak = 0;
  for (double t = 0; t < p.duration_s(); t += 1e-3) vpeak = std::max(vpeak, -p.at(t).v_m_s);
  EXPECT_NEAR(vpeak, vmax, 1e-9);
  // Duration: d / vmax + (time to reach vmax) = d/vmax + vmax/amax + pi amax / (2 J).
  EXPECT_NEAR(p.duration_s(), 0.143 / vmax + vmax / amax + kPi * amax / (2 * J), 1e-9);
  // A short move never reaches vmax and still ends at rest on target.
  const MotionProfile q = plan_move(0.0, 1e-3, vmax, amax, J);
  EXPECT_NEAR(q.end().x_m, 1e-3, 1e-12);
  EXPECT_NEAR(q.end().v_m_s, 0.0, 1e-12);
  EXPECT_EQ(plan_move(0.02, 0.02, vmax, amax, J).duration_s(), 0.0);
}

}  // namespace
}  // namespace shakelab::rt

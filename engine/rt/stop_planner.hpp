#pragma once
/// @file The stop planner (issue 12): from the table's state at the instant of a trip or an
/// abort, the gentlest jerk-limited deceleration to rest that stays inside the stroke, and the
/// rest-to-rest move that brings the table back to centre afterwards. Pure functions of their
/// arguments (no state, no allocation, bounded work: a few hundred closed-form evaluations),
/// so they run on the loop in the cycle that trips. SI units.
///
/// A stop is one velocity change to zero: a raised-cosine ramp of the acceleration from its
/// value at the trip to a peak deceleration A, A held, a ramp back to 0 (MotionProfile). From
/// rest acceleration (a0 = 0) it takes T = v0/A + pi A/(2 J) and travels D(A) = v0 T / 2,
/// which falls as A rises up to the triangular profile A* = sqrt(2 J v0 / pi). The planner
/// works down a list of tiers and takes the first that fits:
///   1. the smallest A in [accel_min, accel_limit] at the jerk limit inside the preferred
///      bounds (the stroke interlock's);
///   2. the same inside the hard bounds (the end stops minus a margin);
///   3. A = accel_limit with the smallest jerk up to jerk_max that fits the hard bounds (the
///      acceleration limit outranks the jerk limit: a shorter ramp is the lesser harm);
///   4. the smallest A up to accel_max at jerk_max inside the hard bounds: physics left no
///      choice, and the plan says so;
///   5. accel_max at jerk_max, which cannot keep the table inside the hard bounds.
#include <cstdint>

#include "engine/rt/motion_profile.hpp"

namespace shakelab::rt {

/// Stroke bounds for the profile's own displacement, m (lo < hi).
struct StrokeBounds {
  double lo_m = -1.0;
  double hi_m = 1.0;
  [[nodiscard]] bool contain(double lo, double hi) const noexcept {
    return lo >= lo_m && hi <= hi_m;
  }
};

struct StopLimits {
  double accel_min_m_s2 = 1.0;    ///< floor: no stop is planned gentler than this
  double accel_limit_m_s2 = 5.0;  ///< ceiling whenever the stroke allows it
  double accel_max_m_s2 = 30.0;   ///< what the hydraulics can give when the stroke does not
  double jerk_m_s3 = 500.0;       ///< peak jerk of the ramps whenever the stroke allows it
  double jerk_max_m_s3 = 1.0e4;   ///< what the hydraulics can give when the stroke does not
};

enum class StopFit : std::uint8_t {
  kPreferred,     ///< inside the preferred bounds at <= accel_limit
  kHard,          ///< inside the hard bounds at <= accel_limit
  kJerkRaised,    ///< inside the hard bounds at accel_limit, only with a jerk above jerk_m_s3
  kAboveLimit,    ///< inside the hard bounds only above accel_limit: physics left no choice
  kCannotFit,     ///< not even accel_max keeps it inside the hard bounds
  kPositionBlind  ///< the position is unknown: planned at accel_limit without bounds
};
[[nodiscard]] const char* to_string(StopFit f) noexcept;

struct StopPlan {
  MotionProfile profile;
  double peak_decel_m_s2 = 0.0;  ///< the A chosen (peak |a| of the profile, a0 included)
  StopFit fit = StopFit::kPreferred;
  [[nodiscard]] bool above_limit() const noexcept {
    return fit == StopFit::kAboveLimit || fit == StopFit::kCannotFit;
  }
};

/// The velocity change from (x0, v0, a0) to rest with peak |a| = A (or less, when the change
/// is too small to reach A) and raised-cosine ramps of peak jerk J. Pure. RT-safe.
[[nodiscard]] MotionProfile stop_profile(double x0_m, double v0_m_s, double a0_m_s2,
                                         double accel_m_s2, double jerk_m_s3) noexcept;

/// Distance travelled by stop_profile from rest acceleration, analytically:
/// D(A) = (|v0| / 2) (|v0| / A + pi A / (2 J)) for A <= A*, and the triangular D(A*) above.
[[nodiscard]] double stop_distance_m(double v0_m_s, double accel_m_s2, double jerk_m_s3) noexcept;

/// Plans the stop from (x0, v0, a0). `position_known` false (a failed displacement sensor):
/// no bounds can be checked, and the stop is planned at accel_limit (kPositionBlind). RT-safe.
[[nodiscard]] StopPlan plan_stop(double x0_m, double v0_m_s, double a0_m_s2,
                                 const StopLimits& limits, const StrokeBounds& preferred,
                                 const StrokeBounds& hard, bool position_known = true) noexcept;

/// Rest-to-rest move from x0 to x1 with peak velocity <= v_max, peak |a| <= a_max and peak
/// jerk <= J: accelerate, coast, decelerate. Pure. RT-safe.
[[nodiscard]] MotionProfile plan_move(double x0_m, double x1_m, double v_max_m_s,
                                      double a_max_m_s2, double jerk_m_s3) noexcept;

/// From (x0, v0), possibly moving: a stop at a_max (or less when the velocity is small), then
/// a rest-to-rest move to x1 (plan_move). What a table still moving at the end of a stop
/// phase gets to come back to centre. Pure. RT-safe.
[[nodiscard]] MotionProfile plan_return(double x0_m, double v0_m_s, double x1_m, double v_max_m_s,
                                        double a_max_m_s2, double jerk_m_s3) noexcept;

}  // namespace shakelab::rt

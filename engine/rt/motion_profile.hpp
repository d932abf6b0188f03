#pragma once
/// @file Jerk-limited motion profiles for stops and re-centering moves: a short list of segments
/// along each of which the acceleration goes from a0 to a1 on a raised cosine,
///   a(t) = a0 + (a1 - a0) (1 - cos(pi t / T)) / 2,
/// so the acceleration and the jerk are continuous everywhere (peak jerk pi |a1 - a0| / (2 T)):
/// a constant-jerk ramp would step the jerk, and a step of jerk rings the oil column (24 Hz,
/// nearly undamped at a closed valve) with an acceleration amplitude of about J / omega. A ramp
/// changes the velocity by (a0 + a1) T / 2, as a linear ramp of the same duration would. Every
/// state is closed form (x, v, a, j). Pure value type, no allocation; RT-safe. SI units.
#include <array>
#include <cstddef>

namespace shakelab::rt {

/// One instant of a profile: displacement, velocity, acceleration, jerk and snap.
struct MotionPoint {
  double x_m = 0.0;
  double v_m_s = 0.0;
  double a_m_s2 = 0.0;
  double j_m_s3 = 0.0;
  double s_m_s4 = 0.0;
};

/// Duration of a raised-cosine ramp from a0 to a1 whose peak jerk is jerk_m_s3:
/// pi |a1 - a0| / (2 J). RT-safe.
[[nodiscard]] double cosine_ramp_s(double a0_m_s2, double a1_m_s2, double jerk_m_s3) noexcept;

class MotionProfile {
 public:
  static constexpr std::size_t kMaxSegments = 10;

  /// Starts an empty profile at (x0, v0) with zero duration.
  void reset(double x0_m, double v0_m_s) noexcept;
  /// Appends a segment of `duration_s` (>= 0) from a0 to a1 (a0 == a1: constant acceleration).
  /// False, and nothing appended, when the profile is full or the duration is negative or not
  /// finite. A segment's a0 should equal the previous segment's a1 (continuity is the caller's).
  bool append(double duration_s, double a0_m_s2, double a1_m_s2) noexcept;
  /// Appends every segment of `next` (which should start where this one ends). False, and
  /// nothing appended, when they do not all fit.
  bool extend(const MotionProfile& next) noexcept;

  /// State at t_s from the start. Before 0: the start. After the end: the end state carried on
  /// at its final acceleration (0 for every stop and move, which end at rest).
  [[nodiscard]] MotionPoint at(double t_s) const noexcept;
  [[nodiscard]] MotionPoint start() const noexcept { return starts_[0]; }
  [[nodiscard]] MotionPoint end() const noexcept { return starts_[count_]; }
  [[nodiscard]] double duration_s() const noexcept { return t0_[count_]; }
  [[nodiscard]] std::size_t segments() const noexcept { return count_; }
  /// Largest |a| and |j| over the profile.
  [[nodiscard]] double peak_accel_m_s2() const noexcept;
  [[nodiscard]] double peak_jerk_m_s3() const noexcept;
  /// Smallest and largest displacement over the profile (exact: the ends of every segment and
  /// every zero of the velocity inside one).
  void displacement_range(double& lo_m, double& hi_m) const noexcept;

 private:
  struct Segment {
    double duration_s = 0.0;
    double a0 = 0.0;
    double a1 = 0.0;
  };
  [[nodiscard]] MotionPoint eval(std::size_t i, double tau_s) const noexcept;

  std::array<Segment, kMaxSegments> seg_{};
  std::array<MotionPoint, kMaxSegments + 1> starts_{};  ///< state at the start of segment i
  std::array<double, kMaxSegments + 1> t0_{};           ///< start time of segment i
  std::size_t count_ = 0;
};

}  // namespace shakelab::rt

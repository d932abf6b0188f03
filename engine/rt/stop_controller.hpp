#pragma once
/// @file The stop controller: tracks a planned stop or re-centering move (rt::MotionProfile)
/// through whichever input the table answers to. Pure functions of their arguments; RT-safe.
///
/// Two plants, two laws (the loop analysis is in README "Real-time loop and safety"):
/// - kForceRate, over feedback linearization (FL jobs, controller kept). FL makes the actuator
///   a source of pressure-force rate, so the table's jerk is dp/M: the stop adds
///     dp = M (j_t + ka e_a + kv e_v + kp e_x)        [N/s]
///   to the setpoint's dp_des (e = target - measured). Rigid closed loop
///   s^3 + ka s^2 + kv s + kp with (60, 400, 1000): poles -52.4 and -3.8 +/- 2.2j 1/s. The
///   gains were chosen for robustness, not speed: over storey masses x0.5-x2, stiffness
///   x0.5-x2, 0-8 storeys and an M estimate off by x0.5-x2 every pole keeps Re <= -0.2 1/s
///   (the collocated force-acceleration pair keeps the ka term passive; kp/s^3 is what a
///   faster position loop would destabilise on a soft tall building). The feed-forward M j_t
///   does the stop; the loop only removes what the feed-forward gets wrong.
/// - kValve, at the servovalve (every other job, and any stop that cannot trust the job's
///   controller): a critically lapped valve is a flow (velocity) source with a 1st-order spool
///   (tau 10 ms) and an oil column (24 Hz at centre with 5080 kg, up to ~120 Hz near the end
///   stops, nearly undamped), so
///     u = (v_t + tau a_t) / Kq + kp e_x + kv e_v + ka e_a      [V]
///   feeds the planned velocity forward through the spool's lag at the no-load velocity gain
///   Kq, and the acceleration term damps the oil column (a PD on x and v alone puts that pole
///   pair in the right half plane). With (40, 2, 0.1): over x in +/-0.145 m, moving mass
///   3080-12000 kg and Kq x0.7-x1.2 the slowest pole is -13 1/s and the oil column keeps
///   zeta >= 0.02 (its damping cannot be raised much through the spool's 16 Hz lag).
#include <cstdint>

#include "engine/rt/motion_profile.hpp"

namespace shakelab::rt {

/// Which input of the plant a stop acts through.
enum class StopActuation : std::uint8_t {
  kForceRate,  ///< added to the FL setpoint's dp_des (FL jobs whose controller is kept)
  kValve,      ///< servovalve voltage
};
[[nodiscard]] const char* to_string(StopActuation a) noexcept;

/// What the stop controller knows of the plant; filled off the loop from the identification
/// (FL jobs) or the data sheet (jobs::KnownPlant).
struct StopModel {
  double moving_mass_kg = 5080.0;            ///< M of dp = M j, and of a = Aw dP / M
  double valve_velocity_gain_m_s_v = 0.226;  ///< Kq: no-load table velocity per volt
  double spool_time_constant_s = 0.01;       ///< tau of the spool (Eq 1)
  double piston_area_m2 = 5.9e-3;            ///< Aw: acceleration from pressures, a failed a
  double bulk_modulus_pa = 1.5e9;            ///< beta: the oil column's compliance
  double chamber_volume_m3 = 8.86e-4;        ///< v0 at mid-stroke
  /// Oil-column stiffness at x: beta Aw^2 (1/(v0 + Aw x) + 1/(v0 - Aw x)), N/m. RT-safe.
  [[nodiscard]] double oil_stiffness_n_m(double x_m) const noexcept;
  void validate() const;  ///< throws std::invalid_argument on non-finite or non-positive values
};

/// Gains of both laws (see the file comment for the analysis).
struct StopGains {
  double valve_kp_v_m = 40.0;     ///< V/m
  double valve_kv_v_m_s = 2.0;    ///< V/(m/s)
  double valve_ka_v_m_s2 = 0.1;   ///< V/(m/s^2): damps the oil column
  double force_ka_1_s = 400.0;    ///< jerk per acceleration error, 1/s
  double force_kv_1_s2 = 12000.0; ///< jerk per velocity error, 1/s^2
  double force_kp_1_s3 = 1.0e5;   ///< jerk per displacement error, 1/s^3
  void validate() const;          ///< throws std::invalid_argument on non-finite or < 0 values
};

/// The table's state as the stop may use it: measured x and a (or a substitute), estimated v.
/// A channel that cannot be trusted is left out of the law (its term is dropped).
struct StopFeedback {
  double x_m = 0.0;
  double v_m_s = 0.0;
  double a_m_s2 = 0.0;
  bool x_trusted = true;
  bool a_trusted = true;
};

/// kValve law: feed-forward of `ff` (the planned motion) plus feedback towards `target` (the
/// whole motion the table should have: the plan, plus a faded reference when one is still
/// played by the job's own drive). RT-safe.
[[nodiscard]] double stop_valve_command_v(const StopGains& g, const StopModel& model,
                                          const MotionPoint& ff, const MotionPoint& target,
                                          const StopFeedback& fb) noexcept;

/// kForceRate law: the pressure-force rate (N/s) to add to the FL setpoint. RT-safe.
[[nodiscard]] double stop_force_rate_n_s(const StopGains& g, const StopModel& model,
                                         const MotionPoint& ff, const MotionPoint& target,
                                         const StopFeedback& fb) noexcept;

}  // namespace shakelab::rt

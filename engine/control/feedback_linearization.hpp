#pragma once
/// @file Feedback linearization of the servovalve-actuator (paper Section 3.1, Eqs 10-19) and
/// the spool-dynamics inversion (Eq 20 with Eq 21). Sign conventions and the corrected F1-/F2
/// are those of /work/shared/docs/model.md.
#include "engine/sysid/identification_result.hpp"

namespace shakelab::control {

/// What the FL law knows of the hydraulics: the IDENTIFIED Aw, beta, g, C_sp, tau_sp
/// (sysid::HydraulicEstimate) plus the quantities a lab knows by construction (v0, Ps, PR) and
/// the valve's input limit. Never the simulator's true parameters (tests may build one from
/// them on purpose). SI units.
struct FlParams {
  double area_m2 = 0.0;                ///< Aw
  double bulk_modulus_pa = 0.0;        ///< beta
  double flow_gain = 0.0;              ///< g = Cd K_sp sqrt(2/rho), m^3/s per (m sqrt(Pa))
  double spool_gain_m_v = 0.0;         ///< C_sp
  double spool_time_constant_s = 0.0;  ///< tau_sp
  double chamber_volume_m3 = 0.0;      ///< v0, known
  double supply_pressure_pa = 0.0;     ///< Ps, known (nominal; the measured one is noisier)
  double return_pressure_pa = 0.0;     ///< PR, known
  double valve_limit_v = 10.0;         ///< |u| limit of the servovalve input

  /// Builds the FL parameters from an identification. Throws std::invalid_argument (with the
  /// offending numbers) if any identified or known value is non-positive or not finite.
  static FlParams from_estimate(const sysid::HydraulicEstimate& est, double chamber_volume_m3,
                                double supply_pressure_pa, double return_pressure_pa,
                                double valve_limit_v);
  /// Nominal |F1| at mid-stroke, P1 = P2 = Ps/2: beta Aw g 2 sqrt((Ps-PR)/2) / v0. Scale of the
  /// |F1| guard.
  [[nodiscard]] double nominal_f1() const noexcept;
};

/// The terms of Eq 11: Aw (dP1/dt - dP2/dt) = y F1 + F2 + F3. F3 (leakage) is zero: the
/// identification model (Eq 23) has no leakage, as in the paper.
struct FlTerms {
  double f1 = 0.0;  ///< N/(s m)
  double f2 = 0.0;  ///< N/s
  double f3 = 0.0;  ///< N/s
};

/// Eqs 12-18 at one instant. positive_branch selects F1+ (y >= 0) or F1- (y < 0). Chamber
/// volumes are floored at 1e-3 v0 so a measurement beyond the stroke cannot divide by zero.
/// Pure, RT-safe.
[[nodiscard]] FlTerms fl_terms(const FlParams& p, bool positive_branch, double x_m, double v_m_s,
                               double p1_pa, double p2_pa) noexcept;

/// Eq 19: y_des = (Aw dP_des - F2 - F3) / F1. |F1| is floored at kF1GuardFraction times the
/// nominal F1 (keeping its sign) so that a chamber near supply or return pressure — where the
/// flow gain vanishes — asks for a large but finite spool, which Eq 20's clamp then bounds.
/// Pure, RT-safe.
inline constexpr double kF1GuardFraction = 1e-3;
[[nodiscard]] double fl_spool_demand(const FlParams& p, const FlTerms& t,
                                     double dp_des_n_s) noexcept;

/// The |F1| floor of fl_spool_demand(): kF1GuardFraction * p.nominal_f1(). Pure.
[[nodiscard]] double f1_guard(const FlParams& p) noexcept;
/// fl_spool_demand() with its guard precomputed (f1_guard()): the same result without the
/// square root and divisions of nominal_f1() in every cycle. Pure, RT-safe.
[[nodiscard]] double fl_spool_demand(const FlTerms& t, double dp_des_n_s,
                                     double f1_guard_n_s_m) noexcept;

/// Eq 20: u_FL = (tau_sp dy_des/dt + y_des) / C_sp, clamped to +/- valve_limit_v. Pure, RT-safe.
[[nodiscard]] double spool_inversion_voltage(const FlParams& p, double y_des_m,
                                             double dy_des_m_s) noexcept;

/// The spool position that makes a held voltage u reach y_target at the end of one step of
/// Eq 1 from y_now, inverted: u = (y_target - e y_now) / ((1 - e) C_sp), e = exp(-dt/tau).
/// ShakeLab's improved variant (issue 8) uses it in place of Eq 20; it removes the half-step
/// lag of the BDF4 inversion against a held command. Clamped like Eq 20. Pure, RT-safe.
[[nodiscard]] double held_command_inversion_voltage(const FlParams& p, double dt_s, double y_now_m,
                                                    double y_target_m) noexcept;

/// held_command_inversion_voltage() with e = exp(-dt/tau) and (1 - e) C_sp computed once (off
/// the cycle): voltage() gives the same result, bit for bit, with no exp() per call.
struct HeldCommandInversion {
  double decay = 0.0;        ///< e = exp(-dt/tau_sp), the spool's decay over one held step
  double denominator = 0.0;  ///< (1 - e) C_sp, m/V
  double valve_limit_v = 10.0;

  HeldCommandInversion() = default;
  HeldCommandInversion(const FlParams& p, double dt_s) noexcept;
  /// The held voltage taking the spool from y_now_m to y_target_m in one step, clamped to
  /// +/- valve_limit_v. Pure, RT-safe.
  [[nodiscard]] double voltage(double y_now_m, double y_target_m) const noexcept;
};

}  // namespace shakelab::control

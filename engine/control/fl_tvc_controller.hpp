#pragma once
/// @file The paper's controller (Sections 3.1, 3.4): feedback linearization driven by the
/// desired pressure-force derivative, spool-dynamics inversion, and the parallel TVC.
/// ControllerKind::kFlTvc and kFl are this class with the TVC on or off.
#include "engine/control/bdf4.hpp"
#include "engine/control/controller_config.hpp"
#include "engine/control/cycle_controller.hpp"
#include "engine/control/feedback_linearization.hpp"

namespace shakelab::control {

/// Which spool position decides the Eq 19 branch.
enum class BranchSource {
  /// The previous cycle's y_des (default). Noise-free and deterministic; the spool tracks it
  /// within a fraction of a step through Eq 20, so the sign agrees with the real spool except
  /// within a step of a zero crossing, where F1+ and F1- differ least (small load pressure) —
  /// the measured spool (noise 5e-7 m rms) would chatter between branches there instead.
  kPreviousDemand,
  /// The measured spool position of this cycle (the paper's "spool position at the previous
  /// iteration" read literally from the sensor).
  kMeasuredSpool,
};

struct FlTvcOptions {
  double dt_s = 1e-4;
  bool tvc_enabled = true;  ///< false: ControllerKind::kFl
  TvcGains gains;           ///< Eq 24, SI
  BranchSource branch = BranchSource::kPreviousDemand;
  /// kPaper: Eq 20 (BDF4) spool inversion, TVC voltage added at the valve input.
  /// kImproved (issue 8): the spool inversion is exact for a command held over the step
  /// (held_command_inversion_voltage, from the controller's own model of the spool, Eq 1), and
  /// the TVC acts on the spool target (C_sp * u_TVC added to y_des before the inversion), so
  /// the spool lag tau_sp no longer sits inside the TVC loop: the loop is an integrator
  /// instead of the lightly damped second-order pole of the paper variant (~57.6 Hz for
  /// gains 1/0.5/0.25).
  Variant variant = Variant::kPaper;
  /// Velocity in Eq 19's F2 (the flow the piston's motion takes, -beta Aw^2 v (1/V1 + 1/V2)):
  /// false = the estimate v_hat (the paper), true = the setpoint's reference velocity. With the
  /// reference the oil column's reaction to v - v_ref stays and pulls the table onto the
  /// reference (hydraulic stiffness 2 beta Aw^2 / v0 = 1.2e8 N/m), and the estimate's sensor
  /// noise stays out of F2. The reference is taken one step ahead, v_ref + dt a_ref: the demand
  /// computed now acts from the next step on (measured on the paper reference with a noise-free
  /// identification and run: 0.0073 -> 0.0022 m/s^2, the optimum of leads 0.75-1.5 steps).
  /// from_config sets it from IfShaping::f2_reference_velocity for the
  /// improved variant only.
  bool f2_reference_velocity = false;

  /// kFlTvc -> TVC on, kFl -> off; anything else throws std::invalid_argument.
  static FlTvcOptions from_config(const ControllerConfig& cfg, double dt_s);
};

/// Per cycle (all noexcept, allocation-free), with v_hat the cycle's velocity estimate (the
/// caller's complementary filter of x_meas and a_meas):
///   y_des = Eq 19 with measured x, P1, P2, the estimate v_hat and the setpoint's dp_des
///   u_FL  = Eq 20 with Eq 21 (BDF4) for dy_des/dt, clamped to +/- the valve limit
///   u     = u_FL + u_TVC (Eq 24, if enabled), clamped to +/- the valve limit.
/// Variant::kImproved replaces the last two lines (see FlTvcOptions::variant):
///   y_tgt = y_des + C_sp u_TVC;  u = held-command inversion from y_model to y_tgt;
///   y_model <- exp(-dt/tau) y_model + (1 - exp(-dt/tau)) C_sp u.
class FlTvcController final : public CycleController {
 public:
  /// What the last update() computed, for recording and tests.
  struct Diagnostics {
    double y_des_m = 0.0;
    double dy_des_m_s = 0.0;
    double u_fl_v = 0.0;
    double u_tvc_v = 0.0;
    double v_hat_m_s = 0.0;
    bool positive_branch = true;
  };

  FlTvcController(const FlParams& params, const FlTvcOptions& options);
  void reset() noexcept override;
  [[nodiscard]] double update(const io::Measurements& m, double velocity_m_s,
                              const Setpoint& sp) noexcept override;
  [[nodiscard]] const Diagnostics& last() const noexcept { return last_; }
  [[nodiscard]] const FlParams& params() const noexcept { return params_; }
  [[nodiscard]] const FlTvcOptions& options() const noexcept { return options_; }

 private:
  FlParams params_;
  FlTvcOptions options_;
  Bdf4Differentiator bdf4_;
  double y_prev_m_ = 0.0;
  double y_model_m_ = 0.0;     ///< kImproved: spool predicted by Eq 1 from the commands written
  HeldCommandInversion held_;  ///< exp(-dt/tau_sp) and (1 - e) C_sp, identified tau
  double f1_guard_ = 0.0;      ///< fl_spool_demand()'s |F1| floor
  Diagnostics last_;
};

/// u = sp.u_ff_v: the classical method's drive, open-loop records and identification
/// excitation all reach the valve this way. RT-safe.
class FeedForwardController final : public CycleController {
 public:
  void reset() noexcept override {}
  [[nodiscard]] double update(const io::Measurements& /*m*/, double /*velocity_m_s*/,
                              const Setpoint& sp) noexcept override {
    return sp.u_ff_v;
  }
};

}  // namespace shakelab::control

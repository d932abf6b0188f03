#include "engine/control/fl_tvc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/control/tvc.hpp"

namespace shakelab::control {

FlTvcOptions FlTvcOptions::from_config(const ControllerConfig& cfg, double dt_s) {
  if (cfg.kind != ControllerKind::kFlTvc && cfg.kind != ControllerKind::kFl) {
    std::ostringstream os;
    os << "FlTvcController serves kinds fl_tvc and fl only; got kind "
       << static_cast<int>(cfg.kind);
    throw std::invalid_argument(os.str());
  }
  FlTvcOptions o;
  o.dt_s = dt_s;
  o.tvc_enabled = cfg.kind == ControllerKind::kFlTvc;
  o.gains = cfg.tvc;
  o.variant = cfg.variant;
  o.f2_reference_velocity =
      cfg.variant == Variant::kImproved && cfg.if_shaping.f2_reference_velocity;
  return o;
}

FlTvcController::FlTvcController(const FlParams& params, const FlTvcOptions& options)
    : params_(params), options_(options), bdf4_(options.dt_s) {
  // Validate through the same checks an identification goes through.
  sysid::HydraulicEstimate est;
  est.area_m2 = params.area_m2;
  est.bulk_modulus_pa = params.bulk_modulus_pa;
  est.flow_gain = params.flow_gain;
  est.spool_gain_m_v = params.spool_gain_m_v;
  est.spool_time_constant_s = params.spool_time_constant_s;
  (void)FlParams::from_estimate(est, params.chamber_volume_m3, params.supply_pressure_pa,
                                params.return_pressure_pa, params.valve_limit_v);
  // Constants of every cycle computed once: the held inversion's exp() and the F1 floor's
  // square root and divisions (same values, bit for bit).
  held_ = HeldCommandInversion(params_, options.dt_s);
  f1_guard_ = f1_guard(params_);
  reset();
}

void FlTvcController::reset() noexcept {
  bdf4_.reset(0.0);
  y_prev_m_ = 0.0;
  y_model_m_ = 0.0;
  last_ = Diagnostics{};
}

double FlTvcController::update(const io::Measurements& m, double velocity_m_s,
                               const Setpoint& sp) noexcept {
  const double v_hat = velocity_m_s;
  const bool positive =
      options_.branch == BranchSource::kMeasuredSpool ? m.spool_m >= 0.0 : y_prev_m_ >= 0.0;
  // The spool reaches this cycle's demand at the step's end, so the force derivative it asks
  // for acts over the next step (the drive is advanced by that step too, IfShaping::
  // advance_samples): the piston flow F2 must cancel is the reference's one step ahead.
  const double v_f2 =
      options_.f2_reference_velocity ? sp.v_ref_m_s + options_.dt_s * sp.a_ref_m_s2 : v_hat;
  const FlTerms terms = fl_terms(params_, positive, m.x_m, v_f2, m.p1_pa, m.p2_pa);  // Eqs 12-18
  const double y_des = fl_spool_demand(terms, sp.dp_des_n_s, f1_guard_);             // Eq 19
  const double dy_des = bdf4_.update(y_des);                                         // Eq 21
  const double u_tvc = options_.tvc_enabled ? tvc_voltage(options_.gains, sp.d_ref_m, sp.v_ref_m_s,
                                                          sp.a_ref_m_s2, m.x_m, v_hat, m.a_m_s2)
                                            : 0.0;  // Eq 24
  y_prev_m_ = y_des;
  if (options_.variant == Variant::kImproved) {
    // The TVC asks for the spool its voltage would hold in steady state; the exact inversion
    // then delivers it one step later instead of through the spool's first-order lag.
    const double y_target = y_des + params_.spool_gain_m_v * u_tvc;
    const double u = held_.voltage(y_model_m_, y_target);
    y_model_m_ = held_.decay * y_model_m_ + (1.0 - held_.decay) * params_.spool_gain_m_v * u;
    last_ = Diagnostics{y_des, dy_des, u, u_tvc, v_hat, positive};  // u_fl_v: the whole command
    return u;
  }
  const double u_fl = spool_inversion_voltage(params_, y_des, dy_des);  // Eq 20
  last_ = Diagnostics{y_des, dy_des, u_fl, u_tvc, v_hat, positive};
  return std::clamp(u_fl + u_tvc, -params_.valve_limit_v, params_.valve_limit_v);
}

}  // namespace shakelab::control

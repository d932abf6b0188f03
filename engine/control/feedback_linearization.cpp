#include "engine/control/feedback_linearization.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shakelab::control {
namespace {

// sgn(d) sqrt|d|: the orifice law of Eqs 2-3 with its sign.
double signed_sqrt(double d) noexcept { return d >= 0.0 ? std::sqrt(d) : -std::sqrt(-d); }

double clamp_v(double u, double limit) noexcept { return std::clamp(u, -limit, limit); }

}  // namespace

FlParams FlParams::from_estimate(const sysid::HydraulicEstimate& est, double chamber_volume_m3,
                                 double supply_pressure_pa, double return_pressure_pa,
                                 double valve_limit_v) {
  FlParams p;
  p.area_m2 = est.area_m2;
  p.bulk_modulus_pa = est.bulk_modulus_pa;
  p.flow_gain = est.flow_gain;
  p.spool_gain_m_v = est.spool_gain_m_v;
  p.spool_time_constant_s = est.spool_time_constant_s;
  p.chamber_volume_m3 = chamber_volume_m3;
  p.supply_pressure_pa = supply_pressure_pa;
  p.return_pressure_pa = return_pressure_pa;
  p.valve_limit_v = valve_limit_v;
  const auto ok = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!ok(p.area_m2) || !ok(p.bulk_modulus_pa) || !ok(p.flow_gain) || !ok(p.spool_gain_m_v) ||
      !ok(p.spool_time_constant_s) || !ok(p.chamber_volume_m3) || !ok(p.valve_limit_v) ||
      !std::isfinite(p.return_pressure_pa) || !(p.supply_pressure_pa > p.return_pressure_pa)) {
    std::ostringstream os;
    os << "feedback linearization parameters must be positive and finite (Ps > PR): Aw="
       << p.area_m2 << " beta=" << p.bulk_modulus_pa << " g=" << p.flow_gain
       << " C_sp=" << p.spool_gain_m_v << " tau_sp=" << p.spool_time_constant_s
       << " v0=" << p.chamber_volume_m3 << " Ps=" << p.supply_pressure_pa
       << " PR=" << p.return_pressure_pa << " valve_limit=" << p.valve_limit_v;
    throw std::invalid_argument(os.str());
  }
  return p;
}

double FlParams::nominal_f1() const noexcept {
  return bulk_modulus_pa * area_m2 * flow_gain * 2.0 *
         std::sqrt(0.5 * (supply_pressure_pa - return_pressure_pa)) / chamber_volume_m3;
}

FlTerms fl_terms(const FlParams& p, bool positive_branch, double x_m, double v_m_s, double p1_pa,
                 double p2_pa) noexcept {
  const double v_floor = 1e-3 * p.chamber_volume_m3;
  const double v1 = std::max(p.chamber_volume_m3 + p.area_m2 * x_m, v_floor);
  const double v2 = std::max(p.chamber_volume_m3 - p.area_m2 * x_m, v_floor);
  const double ps = p.supply_pressure_pa;
  const double pr = p.return_pressure_pa;
  const double k = p.bulk_modulus_pa * p.area_m2;
  FlTerms t;
  // Eq 13 (F1+, y >= 0: supply -> chamber 1, chamber 2 -> return) and Eq 16 (F1-, y < 0:
  // chamber 1 -> return, supply -> chamber 2), with model.md's P1-PR in F1-.
  t.f1 = positive_branch
             ? k * p.flow_gain * (signed_sqrt(ps - p1_pa) / v1 + signed_sqrt(p2_pa - pr) / v2)
             : k * p.flow_gain * (signed_sqrt(p1_pa - pr) / v1 + signed_sqrt(ps - p2_pa) / v2);
  // Eq 14: the minus sign the text extraction lost.
  t.f2 = -k * p.area_m2 * v_m_s * (1.0 / v1 + 1.0 / v2);
  t.f3 = 0.0;
  return t;
}

double f1_guard(const FlParams& p) noexcept { return kF1GuardFraction * p.nominal_f1(); }

double fl_spool_demand(const FlTerms& t, double dp_des_n_s, double f1_guard_n_s_m) noexcept {
  double f1 = t.f1;
  if (std::abs(f1) < f1_guard_n_s_m) f1 = f1 < 0.0 ? -f1_guard_n_s_m : f1_guard_n_s_m;
  return (dp_des_n_s - t.f2 - t.f3) / f1;  // Eq 19
}

double fl_spool_demand(const FlParams& p, const FlTerms& t, double dp_des_n_s) noexcept {
  return fl_spool_demand(t, dp_des_n_s, f1_guard(p));
}

double spool_inversion_voltage(const FlParams& p, double y_des_m, double dy_des_m_s) noexcept {
  return clamp_v((p.spool_time_constant_s * dy_des_m_s + y_des_m) / p.spool_gain_m_v,
                 p.valve_limit_v);  // Eq 20
}

HeldCommandInversion::HeldCommandInversion(const FlParams& p, double dt_s) noexcept
    : decay(std::exp(-dt_s / p.spool_time_constant_s)),
      denominator((1.0 - decay) * p.spool_gain_m_v),
      valve_limit_v(p.valve_limit_v) {}

double HeldCommandInversion::voltage(double y_now_m, double y_target_m) const noexcept {
  return clamp_v((y_target_m - decay * y_now_m) / denominator, valve_limit_v);
}

double held_command_inversion_voltage(const FlParams& p, double dt_s, double y_now_m,
                                      double y_target_m) noexcept {
  return HeldCommandInversion(p, dt_s).voltage(y_now_m, y_target_m);
}

}  // namespace shakelab::control

#include "engine/rt/stop_controller.hpp"

#include "engine/enum_tables.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shakelab::rt {

namespace {

struct Field {
  const char* name;
  double v;
};

template <std::size_t N>
void check_fields(const char* what, const Field (&fields)[N], bool strictly_positive) {
  for (const auto& f : fields) {
    if (!std::isfinite(f.v) || f.v < 0.0 || (strictly_positive && f.v == 0.0)) {
      std::ostringstream os;
      os << what << ": " << f.name << " = " << f.v << " must be finite and "
         << (strictly_positive ? "> 0" : ">= 0");
      throw std::invalid_argument(os.str());
    }
  }
}

// Feedback terms on the trusted channels only.
struct Errors {
  double x, v, a;
};
Errors errors(const MotionPoint& target, const StopFeedback& fb) noexcept {
  return {fb.x_trusted ? target.x_m - fb.x_m : 0.0, target.v_m_s - fb.v_m_s,
          fb.a_trusted ? target.a_m_s2 - fb.a_m_s2 : 0.0};
}

}  // namespace

const char* to_string(StopActuation a) noexcept { return enum_name(a); }

void StopModel::validate() const {
  const Field f[] = {{"moving_mass_kg", moving_mass_kg},
                     {"valve_velocity_gain_m_s_v", valve_velocity_gain_m_s_v},
                     {"spool_time_constant_s", spool_time_constant_s},
                     {"piston_area_m2", piston_area_m2},
                     {"bulk_modulus_pa", bulk_modulus_pa},
                     {"chamber_volume_m3", chamber_volume_m3}};
  check_fields("stop model", f, true);
}

double StopModel::oil_stiffness_n_m(double x_m) const noexcept {
  // Chamber volumes kept positive: near an end stop the column stiffens without bound.
  const double swing = std::clamp(piston_area_m2 * x_m, -0.95 * chamber_volume_m3,
                                  0.95 * chamber_volume_m3);
  return bulk_modulus_pa * piston_area_m2 * piston_area_m2 *
         (1.0 / (chamber_volume_m3 + swing) + 1.0 / (chamber_volume_m3 - swing));
}

void StopGains::validate() const {
  const Field f[] = {{"valve_kp_v_m", valve_kp_v_m},   {"valve_kv_v_m_s", valve_kv_v_m_s},
                     {"valve_ka_v_m_s2", valve_ka_v_m_s2}, {"force_ka_1_s", force_ka_1_s},
                     {"force_kv_1_s2", force_kv_1_s2}, {"force_kp_1_s3", force_kp_1_s3}};
  check_fields("stop gains", f, false);
}

double stop_valve_command_v(const StopGains& g, const StopModel& model, const MotionPoint& ff,
                            const MotionPoint& target, const StopFeedback& fb) noexcept {
  const Errors e = errors(target, fb);
  // Flow for the planned velocity plus the oil column's compression (M j / k), as a velocity;
  // the spool lags its command by tau, so command what it must deliver tau from now.
  const double c = model.moving_mass_kg / model.oil_stiffness_n_m(fb.x_trusted ? fb.x_m
                                                                               : target.x_m);
  const double w = ff.v_m_s + c * ff.j_m_s3;
  const double dw = ff.a_m_s2 + c * ff.s_m_s4;
  const double u_ff = (w + model.spool_time_constant_s * dw) / model.valve_velocity_gain_m_s_v;
  const double u = u_ff + g.valve_kp_v_m * e.x + g.valve_kv_v_m_s * e.v + g.valve_ka_v_m_s2 * e.a;
  return std::isfinite(u) ? u : 0.0;
}

double stop_force_rate_n_s(const StopGains& g, const StopModel& model, const MotionPoint& ff,
                           const MotionPoint& target, const StopFeedback& fb) noexcept {
  const Errors e = errors(target, fb);
  const double jerk = ff.j_m_s3 + g.force_ka_1_s * e.a + g.force_kv_1_s2 * e.v + g.force_kp_1_s3 * e.x;
  const double dp = model.moving_mass_kg * jerk;
  return std::isfinite(dp) ? dp : 0.0;
}

}  // namespace shakelab::rt

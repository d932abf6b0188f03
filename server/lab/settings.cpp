#include "server/lab/settings.hpp"

#include "engine/jobs/job_memory.hpp"

namespace shakelab::server::lab {

api::SpecLimits spec_limits(const Config& cfg) {
  api::SpecLimits l;
  l.dt_s = cfg.plant.dt_s;
  l.valve_limit_v = cfg.plant.hydraulic.valve_input_limit_v;
  l.stroke_limit_m = cfg.interlocks.stroke_limit_m;
  l.velocity_limit_m_s = cfg.interlocks.velocity_limit_m_s;
  l.default_variant = cfg.controller.variant;
  l.default_tvc_gains = cfg.controller.tvc_gains;
  l.default_velocity_crossover_hz = cfg.controller.velocity_crossover_hz;
  l.min_played_duration_s = cfg.controller.fade_in_s + cfg.controller.fade_out_s;
  const auto& h = cfg.plant.hydraulic;
  l.max_accel_m_s2 = (h.supply_pressure_pa - h.return_pressure_pa) * h.area_m2 /
                     (cfg.plant.structure.table_mass_kg + h.rod_mass_kg);
  l.default_if_shaping = cfg.controller.if_shaping;
  return l;
}

api::IdentificationLimits identification_limits(const Config& cfg) {
  api::IdentificationLimits l;
  l.dt_s = cfg.plant.dt_s;
  return l;
}

rt::InterlockLimits interlock_limits(const Config& cfg) {
  rt::InterlockLimits l = cfg.interlocks;
  l.valve_limit_v = cfg.plant.hydraulic.valve_input_limit_v;  // the plant's, even if edited
  return l;
}

std::size_t settle_cycles(const Config& cfg) {
  return jobs::settle_cycles(interlock_limits(cfg), rt::StopParams{}, cfg.plant.dt_s);
}

}  // namespace shakelab::server::lab

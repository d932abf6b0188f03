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
  const auto& c = cfg.interlocks;
  rt::InterlockLimits l;
  l.stroke_limit_m = c.stroke_limit_m;
  l.velocity_limit_m_s = c.velocity_limit_m_s;
  l.pressure_min_pa = c.pressure_min_pa;
  l.pressure_max_pa = c.pressure_max_pa;
  l.valve_limit_v = cfg.plant.hydraulic.valve_input_limit_v;
  l.saturation_time_s = c.saturation_time_s;
  l.rms_window_s = c.rms_window_s;
  l.frozen_cycles = c.frozen_cycles;
  l.deadline_miss_cycles = c.deadline_miss_cycles;
  l.abort_fade_s = c.abort_fade_s;
  l.stop_accel_limit_m_s2 = c.stop_accel_limit_m_s2;
  return l;
}

std::size_t settle_cycles(const Config& cfg) {
  return jobs::settle_cycles(interlock_limits(cfg), rt::StopParams{}, cfg.plant.dt_s);
}

}  // namespace shakelab::server::lab

#pragma once
// Test support only: FL parameters taken from the simulator's TRUE hydraulics, for tests and
// benchmarks that isolate the control law from identification error on purpose.
#include "engine/control/feedback_linearization.hpp"
#include "engine/plant/plant_params.hpp"

namespace shakelab::control::testing {

inline FlParams true_fl(const plant::PlantParams& pp) {
  const auto& h = pp.hydraulic;
  sysid::HydraulicEstimate e;
  e.area_m2 = h.area_m2;
  e.bulk_modulus_pa = h.bulk_modulus_pa;
  e.flow_gain = h.flow_gain();
  e.spool_gain_m_v = h.spool_gain_m_v;
  e.spool_time_constant_s = h.spool_time_constant_s;
  return FlParams::from_estimate(e, h.chamber_volume_m3, h.supply_pressure_pa, h.return_pressure_pa,
                                 h.valve_input_limit_v);
}

}  // namespace shakelab::control::testing

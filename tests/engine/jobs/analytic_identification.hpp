#pragma once
// Test support only: an identification result from the linear model's analytical responses
// and the simulator's true hydraulics, so that job-level tests exercise the stop and the run
// path without the seconds an identification takes. Coherence 1 everywhere in band.
#include <cmath>
#include <complex>
#include <vector>

#include "engine/plant/linear_model.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::jobs::testing {

inline sysid::IdentificationResult analytic_identification(const plant::PlantParams& pp) {
  sysid::IdentificationResult r;
  const auto lin = plant::linearize_mid_stroke(pp);
  for (int k = 0; k <= 4000; ++k) r.response.freq_hz.push_back(0.05 * k);
  const auto& f = r.response.freq_hz;
  r.response.af = plant::accelerance(pp, f);
  r.response.frf = plant::force_rate_frf(pp, f);
  r.voltage_response.freq_hz = f;
  r.voltage_response.af = r.voltage_response.frf = plant::accel_over_voltage(lin, f);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const bool in_band = f[k] >= 0.1 && f[k] <= 100.0;
    r.response.inv.push_back(in_band ? 1.0 / r.response.frf[k] : 0.0);
    r.voltage_response.inv.push_back(in_band ? 1.0 / r.voltage_response.frf[k] : 0.0);
    r.response.coherence.push_back(in_band ? 1.0 : 0.0);
    r.voltage_response.coherence.push_back(in_band ? 1.0 : 0.0);
  }
  const auto& h = pp.hydraulic;
  r.hydraulics.area_m2 = h.area_m2;
  r.hydraulics.bulk_modulus_pa = h.bulk_modulus_pa;
  r.hydraulics.flow_gain = h.flow_gain();
  r.hydraulics.rod_damping_ns_m = h.rod_damping_ns_m;
  r.hydraulics.rod_mass_kg = h.rod_mass_kg;
  r.hydraulics.spool_gain_m_v = h.spool_gain_m_v;
  r.hydraulics.spool_time_constant_s = h.spool_time_constant_s;
  return r;
}

}  // namespace shakelab::jobs::testing

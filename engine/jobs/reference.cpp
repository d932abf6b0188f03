#include "engine/jobs/reference.hpp"

#include <algorithm>
#include <cmath>

#include "engine/signal/stats.hpp"

namespace shakelab::jobs {

IntegrationBand integration_band(double content_lo_hz, double content_hi_hz, double dt_s) {
  const double nyquist = 0.5 / dt_s;
  return {0.5 * content_lo_hz, std::min(0.9 * nyquist, 1.25 * content_hi_hz)};
}

BuiltReference build_reference(const ReferenceSpec& spec, double dt_s) {
  BuiltReference out;
  const double nyquist = 0.5 / dt_s;
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, signal::RandomReferenceSpec>) {
          signal::RandomReferenceSpec s = r;
          s.dt_s = dt_s;
          out.a_m_s2 = signal::random_reference(s);
          out.band = integration_band(r.band_lo_hz, r.band_hi_hz, dt_s);
        } else if constexpr (std::is_same_v<T, SweepReference>) {
          out.a_m_s2 =
              signal::sine_sweep(r.f0_hz, r.f1_hz, r.duration_s, r.amplitude_m_s2, dt_s, r.law);
          out.band = integration_band(std::min(r.f0_hz, r.f1_hz), std::max(r.f0_hz, r.f1_hz), dt_s);
        } else {
          std::vector<double> scaled = r.accel_m_s2;
          for (double& v : scaled) v *= r.scale;
          out.a_m_s2 = signal::resample_record(scaled, r.dt_s, dt_s);
          out.band = {0.1, std::min(0.9 * nyquist, 0.5 / r.dt_s)};
        }
      },
      spec);
  return out;
}

std::vector<double> drive_at(const std::vector<double>& samples_v, double dt_in_s, double dt_s) {
  if (std::abs(dt_in_s - dt_s) <= 1e-12 * dt_s) return samples_v;
  return signal::resample_record(samples_v, dt_in_s, dt_s);
}

signal::ReferenceStats played_reference_stats(const BuiltReference& ref, double level_scale,
                                              double dt_s) {
  std::vector<double> a = ref.a_m_s2;
  for (double& v : a) v *= level_scale;
  if (a.size() < 16) {
    signal::ReferenceStats s;
    s.peak_accel_m_s2 = signal::peak_abs(a);
    s.rms_accel_m_s2 = signal::rms(a);
    return s;
  }
  return signal::reference_stats(a, dt_s, ref.band.lo_hz, ref.band.hi_hz);
}

}  // namespace shakelab::jobs

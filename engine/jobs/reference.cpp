#include "engine/jobs/reference.hpp"

#include <algorithm>
#include <cmath>

#include "engine/signal/stats.hpp"

namespace shakelab::jobs {
namespace {

// Conditions a record (already scaled) at its own sample rate, then resamples it to the loop.
void condition(const RecordReference& r, const std::vector<double>& scaled, double dt_s,
               BuiltReference& out) {
  const auto& c = *r.conditioning;
  signal::ConditioningOptions o = c.options;
  ConditioningReport rep;
  const auto before = signal::motion_peaks(scaled, r.dt_s);
  rep.original_peak_accel_m_s2 = signal::peak_abs(scaled);
  rep.original_peak_velocity_m_s = before.velocity_m_s;
  rep.original_peak_displacement_m = before.displacement_m;
  if (c.auto_highpass) {
    const auto ac = signal::choose_highpass(scaled, r.dt_s, o, c.envelope);
    o.highpass_hz = ac.corner_hz;
    rep.highpass_auto = true;
    rep.highpass_fits = ac.feasible;
  }
  rep.highpass_hz = o.highpass_hz.value_or(0.0);
  const auto conditioned = signal::condition_record(scaled, r.dt_s, o);
  const auto cost = signal::conditioning_cost(scaled, conditioned, r.dt_s, 2.0 * rep.highpass_hz,
                                              std::min(50.0, 0.45 / r.dt_s));
  rep.rms_accel_change_rel = cost.rms_accel_change_rel;
  rep.accel_difference_rms_rel = cost.accel_difference_rms_rel;
  rep.spectrum_change_max_rel = cost.spectrum_change_max_rel;
  rep.spectrum_change_at_hz = cost.spectrum_change_at_hz;
  out.a_m_s2 = signal::resample_record(conditioned, r.dt_s, dt_s);
  out.a_given_m_s2 = signal::resample_record(scaled, r.dt_s, dt_s);
  out.band.lo_hz = rep.highpass_hz > 0.0 ? 0.5 * rep.highpass_hz : 0.1;
  out.rest_to_rest = true;
  out.conditioning = rep;
}

}  // namespace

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
          out.band = {0.1, std::min(0.9 * nyquist, 0.5 / r.dt_s)};
          if (r.conditioning)
            condition(r, scaled, dt_s, out);
          else
            out.a_m_s2 = signal::resample_record(scaled, r.dt_s, dt_s);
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
  if (ref.rest_to_rest) {
    // A record at rest at both ends: its peaks are those of the exact integral from rest.
    const auto m = signal::integrate_from_rest(a, dt_s);
    signal::ReferenceStats s;
    s.peak_accel_m_s2 = signal::peak_abs(a);
    s.rms_accel_m_s2 = signal::rms(a);
    s.peak_velocity_m_s = signal::peak_abs(m.velocity);
    s.peak_displacement_m = signal::peak_abs(m.displacement);
    return s;
  }
  return signal::reference_stats(a, dt_s, ref.band.lo_hz, ref.band.hi_hz);
}

}  // namespace shakelab::jobs

#include "server/lab/reference_builder.hpp"

#include <algorithm>
#include <cmath>

#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"
#include "engine/signal/window.hpp"

namespace shakelab::server::lab {

BuiltReference build_reference(const api::SpecDocument& spec, double dt_s) {
  BuiltReference out;
  if (!spec.reference) {
    // open_loop without a reference: a zero reference as long as the drive.
    out.a_m_s2.assign(spec.controller.drive.samples_v.size(), 0.0);
    return out;
  }
  const double nyq = 0.5 / dt_s;
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, api::RandomReference>) {
          signal::RandomReferenceSpec s;
          s.band_lo_hz = r.band_lo_hz;
          s.band_hi_hz = r.band_hi_hz;
          s.duration_s = r.duration_s;
          s.dt_s = dt_s;
          s.seed = r.seed;
          s.window.kind = r.window == api::RandomWindow::kHann ? signal::WindowKind::kHann
                          : r.window == api::RandomWindow::kTukey
                              ? signal::WindowKind::kTukey
                              : signal::WindowKind::kRectangular;
          s.scale = r.peak_accel_m_s2 ? signal::ScaleKind::kPeak : signal::ScaleKind::kRms;
          s.target = r.peak_accel_m_s2 ? *r.peak_accel_m_s2 : r.rms_accel_m_s2.value_or(1.0);
          out.a_m_s2 = signal::random_reference(s);
          // The window spreads the band's edges: integrate an octave below and a quarter above
          // it, or the TVC's displacement reference misses motion the drive does produce and the
          // two fight at the band's low edge (a 0.02 m/s^2 oscillation at ~1 Hz, measured).
          out.band_lo_hz = 0.5 * r.band_lo_hz;
          out.band_hi_hz = std::min(nyq * 0.9, 1.25 * r.band_hi_hz);
        } else if constexpr (std::is_same_v<T, api::SineSweepReference>) {
          out.a_m_s2 =
              signal::sine_sweep(r.f0_hz, r.f1_hz, r.duration_s, r.amplitude_m_s2, dt_s,
                                 r.sweep == api::SweepLaw::kLog ? signal::SweepKind::kLogarithmic
                                                                : signal::SweepKind::kLinear);
          out.band_lo_hz = 0.5 * std::min(r.f0_hz, r.f1_hz);
          out.band_hi_hz = std::min(nyq * 0.9, 1.25 * std::max(r.f0_hz, r.f1_hz));
        } else {
          std::vector<double> scaled = r.accel_m_s2;
          for (double& v : scaled) v *= r.scale;
          out.a_m_s2 = signal::resample_record(scaled, r.dt_s, dt_s);
          // A record carries content down to DC; a table cannot: integrate from 0.1 Hz up to
          // the record's own Nyquist frequency.
          out.band_lo_hz = 0.1;
          out.band_hi_hz = std::min(nyq * 0.9, 0.5 / r.dt_s);
        }
      },
      *spec.reference);
  return out;
}

api::ReferenceSummary summarize(const api::SpecDocument& spec, const BuiltReference& ref,
                                double dt_s) {
  const double g = api::level_gain(spec.level_db);
  std::vector<double> a = ref.a_m_s2;
  for (double& v : a) v *= g;
  if (!spec.reference || a.size() < 16) return api::summarize_reference(dt_s, a, {}, {});
  const auto motion = signal::integrate_band_limited(a, dt_s, ref.band_lo_hz, ref.band_hi_hz);
  return api::summarize_reference(dt_s, a, motion.velocity, motion.displacement);
}

}  // namespace shakelab::server::lab

namespace shakelab::server::lab {
std::vector<double> drive_at(const api::OpenLoopDrive& drive, double dt_s) {
  if (std::abs(drive.dt_s - dt_s) <= 1e-12 * dt_s) return drive.samples_v;
  return signal::resample_record(drive.samples_v, drive.dt_s, dt_s);
}
}  // namespace shakelab::server::lab

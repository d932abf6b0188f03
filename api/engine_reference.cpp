#include "api/engine_reference.hpp"

namespace shakelab::api {

jobs::ReferenceSpec to_engine(const Reference& reference) {
  return std::visit(
      [](const auto& r) -> jobs::ReferenceSpec {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, RandomReference>) {
          signal::RandomReferenceSpec s;
          s.band_lo_hz = r.band_lo_hz;
          s.band_hi_hz = r.band_hi_hz;
          s.duration_s = r.duration_s;
          s.seed = r.seed;
          s.window.kind = r.window == RandomWindow::kHann    ? signal::WindowKind::kHann
                          : r.window == RandomWindow::kTukey ? signal::WindowKind::kTukey
                                                             : signal::WindowKind::kRectangular;
          s.scale = r.peak_accel_m_s2 ? signal::ScaleKind::kPeak : signal::ScaleKind::kRms;
          s.target = r.peak_accel_m_s2 ? *r.peak_accel_m_s2 : r.rms_accel_m_s2.value_or(1.0);
          return s;
        } else if constexpr (std::is_same_v<T, SineSweepReference>) {
          return jobs::SweepReference{r.f0_hz, r.f1_hz, r.duration_s, r.amplitude_m_s2,
                                      r.sweep == SweepLaw::kLog ? signal::SweepKind::kLogarithmic
                                                                : signal::SweepKind::kLinear};
        } else {
          return jobs::RecordReference{r.dt_s, r.accel_m_s2, r.scale};
        }
      },
      reference);
}

jobs::BuiltReference built_reference(const SpecDocument& spec, double dt_s) {
  if (spec.reference) return jobs::build_reference(to_engine(*spec.reference), dt_s);
  jobs::BuiltReference out;
  out.a_m_s2.assign(spec.controller.drive.samples_v.size(), 0.0);
  return out;
}

jobs::RunInputs run_inputs(const SpecDocument& spec, double dt_s) {
  auto ref = built_reference(spec, dt_s);
  jobs::RunInputs in;
  in.a_ref_m_s2 = std::move(ref.a_m_s2);
  in.band_lo_hz = ref.band.lo_hz;
  in.band_hi_hz = ref.band.hi_hz;
  in.controller = spec.controller.config;
  in.level_scale = level_gain(spec.level_db);
  if (spec.controller.config.kind == control::ControllerKind::kOpenLoop)
    in.drive_v = jobs::drive_at(spec.controller.drive.samples_v, spec.controller.drive.dt_s, dt_s);
  return in;
}

ReferenceSummary reference_summary(const SpecDocument& spec, double dt_s) {
  const auto ref = built_reference(spec, dt_s);
  const auto st = jobs::played_reference_stats(ref, level_gain(spec.level_db), dt_s);
  ReferenceSummary s;
  s.dt_s = dt_s;
  s.samples = ref.a_m_s2.size();
  s.duration_s = dt_s * static_cast<double>(s.samples);
  s.peak_accel_m_s2 = st.peak_accel_m_s2;
  s.rms_accel_m_s2 = st.rms_accel_m_s2;
  s.peak_velocity_m_s = st.peak_velocity_m_s;
  s.peak_displacement_m = st.peak_displacement_m;
  return s;
}

}  // namespace shakelab::api

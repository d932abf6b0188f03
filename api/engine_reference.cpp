#include "api/engine_reference.hpp"

namespace shakelab::api {
namespace {

std::optional<jobs::RecordConditioning> conditioning_of(const RecordConditioning& c,
                                                        const SpecLimits& limits, double level_db) {
  if (c.mode != ConditioningMode::kAuto) return std::nullopt;
  jobs::RecordConditioning e;
  e.options.baseline = c.baseline;
  e.options.taper_s = c.taper_s;
  e.options.highpass_hz = c.highpass_hz;
  e.auto_highpass = !c.highpass_hz;
  // The envelope applies to the record as played, i.e. at the spec's level.
  const double g = level_gain(level_db);
  e.envelope.max_displacement_m = limits.stroke_limit_m / g;
  e.envelope.max_velocity_m_s = limits.velocity_limit_m_s / g;
  e.envelope.margin = limits.conditioning_margin;
  return e;
}

}  // namespace

jobs::ReferenceSpec to_engine(const Reference& reference, const SpecLimits& limits,
                              double level_db) {
  return std::visit(
      [&](const auto& r) -> jobs::ReferenceSpec {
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
          return jobs::RecordReference{r.dt_s, r.accel_m_s2, r.scale,
                                       conditioning_of(r.conditioning, limits, level_db)};
        }
      },
      reference);
}

jobs::BuiltReference built_reference(const SpecDocument& spec, double dt_s,
                                     const SpecLimits& limits) {
  if (spec.reference)
    return jobs::build_reference(to_engine(*spec.reference, limits, spec.level_db), dt_s);
  jobs::BuiltReference out;
  out.a_m_s2.assign(spec.controller.drive.samples_v.size(), 0.0);
  return out;
}

jobs::RunInputs run_inputs(const SpecDocument& spec, double dt_s, const SpecLimits& limits) {
  auto ref = built_reference(spec, dt_s, limits);
  jobs::RunInputs in;
  in.a_ref_m_s2 = std::move(ref.a_m_s2);
  in.a_given_m_s2 = std::move(ref.a_given_m_s2);
  in.band_lo_hz = ref.band.lo_hz;
  in.band_hi_hz = ref.band.hi_hz;
  in.rest_to_rest = ref.rest_to_rest;
  // The seismic path (issue 15): below 1 Hz the rigid-mass impedance instead of a noisy
  // identification. (Eq 19's F2 from the reference velocity, which cost El Centro 1.6 % of its
  // rms below 3 Hz with the estimate, is the improved variant's default for every reference:
  // controller.if_shaping.f2_reference_velocity.)
  in.low_frequency_model = ref.rest_to_rest;
  in.controller = spec.controller.config;
  in.level_scale = level_gain(spec.level_db);
  if (spec.controller.config.kind == control::ControllerKind::kOpenLoop)
    in.drive_v = jobs::drive_at(spec.controller.drive.samples_v, spec.controller.drive.dt_s, dt_s);
  return in;
}

ReferenceSummary reference_summary(const SpecDocument& spec, double dt_s,
                                   const SpecLimits& limits) {
  return reference_summary(spec, built_reference(spec, dt_s, limits), spec.level_db, dt_s);
}

ReferenceSummary reference_summary(const SpecDocument& spec, const jobs::BuiltReference& ref,
                                   double level_db, double dt_s) {
  const double g = level_gain(level_db);
  const auto st = jobs::played_reference_stats(ref, g, dt_s);
  ReferenceSummary s;
  s.dt_s = dt_s;
  s.samples = ref.a_m_s2.size();
  s.duration_s = dt_s * static_cast<double>(s.samples);
  s.peak_accel_m_s2 = st.peak_accel_m_s2;
  s.rms_accel_m_s2 = st.rms_accel_m_s2;
  s.peak_velocity_m_s = st.peak_velocity_m_s;
  s.peak_displacement_m = st.peak_displacement_m;
  if (ref.conditioning && spec.reference &&
      std::holds_alternative<RecordReference>(*spec.reference)) {
    const auto& c = *ref.conditioning;
    ConditioningSummary sum;
    sum.requested = std::get<RecordReference>(*spec.reference).conditioning;
    sum.report = c;
    sum.report.original_peak_accel_m_s2 *= g;
    sum.report.original_peak_velocity_m_s *= g;
    sum.report.original_peak_displacement_m *= g;
    s.conditioning = sum;
  }
  return s;
}

}  // namespace shakelab::api

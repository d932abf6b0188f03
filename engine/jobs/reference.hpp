#pragma once
/// @file A reference as the loop will play it: what it is (random, sweep, record), sampled at
/// the control period, and the band of its drift-free integration into the TVC's displacement
/// and velocity references. The one place that policy lives: the service (from a spec) and
/// `shakelab reproduce` both build their references here. Off-line code (allocates, FFTs).
#include <optional>
#include <variant>
#include <vector>

#include "engine/signal/conditioning.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"

namespace shakelab::jobs {

/// Constant-amplitude acceleration sine sweep from f0 to f1 (either direction).
struct SweepReference {
  double f0_hz = 1.0;
  double f1_hz = 80.0;
  double duration_s = 20.0;
  double amplitude_m_s2 = 1.0;
  signal::SweepKind law = signal::SweepKind::kLogarithmic;
};

/// How a record is conditioned before it is played (signal/conditioning.hpp, issue 15).
struct RecordConditioning {
  /// Baseline, taper and, unless auto_highpass, the high-pass corner [Hz].
  signal::ConditioningOptions options;
  /// Choose the lowest corner that keeps the record inside `envelope` (signal::choose_highpass).
  bool auto_highpass = false;
  /// The table's envelope for the record as given, i.e. the limits divided by the level gain
  /// it will be played at [m, m/s].
  signal::TableEnvelope envelope;
};

/// A recorded acceleration history at its own sample period; the played record is
/// scale * accel_m_s2, conditioned when asked at its own rate, resampled to the control period.
struct RecordReference {
  double dt_s = 0.01;
  std::vector<double> accel_m_s2;
  double scale = 1.0;
  std::optional<RecordConditioning> conditioning;
};

/// What the conditioning did and cost, for the record as given (level NOT applied).
struct ConditioningReport {
  bool highpass_auto = false;
  bool highpass_fits = true;  ///< auto: a corner inside the search range fits the envelope
  double highpass_hz = 0.0;   ///< the corner used (0: none)
  double rms_accel_change_rel = 0.0;
  double accel_difference_rms_rel = 0.0;
  double spectrum_change_max_rel = 0.0;  ///< 5 %-damped PSA, above twice the corner
  double spectrum_change_at_hz = 0.0;
  double original_peak_accel_m_s2 = 0.0;
  double original_peak_velocity_m_s = 0.0;  ///< integral from rest of the record as given
  double original_peak_displacement_m = 0.0;
};

/// What a reference is. The random spec's dt_s is replaced by the control period.
using ReferenceSpec = std::variant<signal::RandomReferenceSpec, SweepReference, RecordReference>;

/// Band of the drift-free integration a_ref -> v_ref, d_ref (signal::integrate_band_limited).
struct IntegrationBand {
  double lo_hz = 0.5;
  double hi_hz = 100.0;
};

/// The band for a reference whose content lies in [content_lo_hz, content_hi_hz]: an octave
/// below and a quarter above, at most 0.9 of the Nyquist frequency. A window (or a sweep's
/// taper) spreads the band's edges; integrating only the nominal band leaves the TVC a
/// displacement reference that misses motion the drive does produce, and the two fight at the
/// low edge (a 0.02 m/s^2 oscillation at ~1 Hz, measured through the service).
[[nodiscard]] IntegrationBand integration_band(double content_lo_hz, double content_hi_hz,
                                               double dt_s);

struct BuiltReference {
  std::vector<double> a_m_s2;  ///< at the control period, level NOT applied
  IntegrationBand band;
  /// A conditioned record: it starts and ends at rest (acceleration, velocity, displacement),
  /// so it is played without the loop's acceleration fades and d_ref, v_ref are its exact
  /// integrals from rest.
  bool rest_to_rest = false;
  std::optional<ConditioningReport> conditioning;
  /// A conditioned record as the user gave it (scaled, before conditioning), resampled to
  /// dt_s like a_m_s2 and of its length: what a run's as-given figures compare against. Empty
  /// for any other reference (a_m_s2 is then the reference as given). Level NOT applied.
  std::vector<double> a_given_m_s2;
};

/// Samples a reference at dt_s with its integration band: random and sweep by
/// integration_band() over their content; a record from 0.1 Hz (a table cannot follow DC)
/// up to the record's own Nyquist frequency (capped at 0.9 of ours); a conditioned record from
/// half its high-pass corner, rest to rest. Throws
/// std::invalid_argument on a reference the signal functions refuse.
[[nodiscard]] BuiltReference build_reference(const ReferenceSpec& spec, double dt_s);

/// An open-loop drive at the control period: as given when its step is dt_s, else resampled.
[[nodiscard]] std::vector<double> drive_at(const std::vector<double>& samples_v, double dt_in_s,
                                           double dt_s);

/// Peaks of the reference as played (times level_scale) and of its band-limited velocity and
/// displacement (a rest-to-rest reference: its exact integrals from rest); with fewer than 16
/// samples the integrals are not computed (their peaks 0).
[[nodiscard]] signal::ReferenceStats played_reference_stats(const BuiltReference& ref,
                                                            double level_scale, double dt_s);

}  // namespace shakelab::jobs

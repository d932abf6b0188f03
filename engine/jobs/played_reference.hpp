#pragma once
/// @file The reference a run plays (issue 19): a reference that already starts and ends at rest
/// is played as the user gave it; any other is faded rest-to-rest (its displacement faded,
/// velocity and acceleration derived, so the table ends at rest too). And the run's figures
/// against the reference as given. Off the loop (allocates, FFTs). SI units.
#include <span>
#include <string>
#include <vector>

#include "engine/jobs/run_metrics.hpp"
#include "engine/rt/job.hpp"

namespace shakelab::jobs {

/// The reference the loop plays (issue 19) and why.
struct PlayedReference {
  std::vector<double> a_m_s2;  ///< at dt_s, level NOT applied
  bool as_given = true;        ///< played unmodified
  /// Of the reference as given: |a| at the ends, and |v|, |d| at the ends of its integral from
  /// rest, each relative to its peak.
  double end_accel_rel = 0.0;
  double end_velocity_rel = 0.0;
  double end_displacement_rel = 0.0;
  double fade_s = 0.0;  ///< taper applied at each end (0 when played as given)
  std::string reason;   ///< in words, with the numbers
};

/// The played reference for a given one: unmodified when it starts and ends at rest (|a| and
/// |v| at both ends within `rest_tolerance` of their peaks), or when both fades are 0; otherwise
/// signal::rest_to_rest_taper over max(fade_in_s, fade_out_s) (at most half the record) of the
/// drift-free motion over [band_lo_hz, band_hi_hz], the one the TVC tracks: a record with a
/// small velocity offset, whose integral from rest drifts far, is brought to rest from where
/// the table actually is, not from the drift. Throws std::invalid_argument for an empty
/// reference, dt <= 0, a bad band or negative fades/tolerance.
[[nodiscard]] PlayedReference played_reference(std::span<const double> a_given_m_s2, double dt_s,
                                               double fade_in_s, double fade_out_s,
                                               double rest_tolerance, double band_lo_hz,
                                               double band_hi_hz);

/// Adds the figures against the reference as the user gave it to `m` (run_metrics(job)):
/// `played` is the reference build_run_job played (unscaled), `a_ref` the one it was asked to
/// play (RunInputs::a_ref_m_s2, unscaled, played's length; otherwise only the reason is added)
/// and `a_unconditioned` a conditioned record before its conditioning (RunInputs::a_given_m_s2;
/// empty when a_ref is the reference as given). The true figure needs the recording's a_true.
void add_given_reference_metrics(RunMetrics& m, const rt::Job& job, const PlayedReference& played,
                                 std::span<const double> a_ref,
                                 std::span<const double> a_unconditioned = {});

}  // namespace shakelab::jobs

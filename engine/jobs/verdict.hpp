#pragma once
/// @file The verdict of a finished run (issue 12): a run passes only when it played its whole
/// reference and met every criterion. An aborted, tripped, interrupted or failed run never
/// passes, and the reasons say why in words an operator reads ("aborted at 5.8 s of 20 s by
/// operator"). Off the loop (allocates). SI units.
#include <optional>
#include <string>
#include <vector>

#include "engine/jobs/acceptance.hpp"
#include "engine/jobs/run_metrics.hpp"
#include "engine/rt/job.hpp"

namespace shakelab::jobs {

/// What a run's result claims.
struct Verdict {
  /// true: completed and every criterion met; false: not completed or a criterion missed;
  /// none: completed, but the spec states no criterion (nothing to claim).
  std::optional<bool> passed;
  std::vector<std::string> reasons;  ///< why it did not pass (empty when it passed)
  /// The criteria beyond RMS the spec names, as evaluated (engine/jobs/acceptance.hpp); a
  /// criterion that could not be evaluated (a run too short for the PSD resolution) has no
  /// result and its `*_error` says why (it then fails).
  std::optional<ResponseSpectrumResult> response_spectrum;
  std::optional<std::string> response_spectrum_error;
  std::optional<PsdResult> psd;
  std::optional<std::string> psd_error;
};

/// The criteria a run is judged against (the spec's acceptance block).
struct Criteria {
  std::optional<double> accel_error_rms_m_s2;  ///< RMS error over the tracking phase at most
  /// TRS of the measured acceleration against the RRS over the tracking phase (issue 15).
  std::optional<ResponseSpectrumCriterion> response_spectrum;
  /// Welch PSD of the measured acceleration against the reference's, per line (issue 15).
  std::optional<PsdCriterion> psd;
};

/// Why a job the loop ended early was stopped, beyond its trip: an abort command is an
/// operator's unless the server sent it while shutting down.
enum class EndCause { kLoop, kShutdown };

/// The verdict of a finished run job with metrics `m` (run_metrics(job)). `dt_s` converts
/// sample indices to seconds. A job in any status other than completed fails; the criteria
/// beyond RMS are still evaluated over what it tracked (reported, never a pass).
[[nodiscard]] Verdict run_verdict(const rt::Job& job, const RunMetrics& m, const Criteria& c,
                                  double dt_s, EndCause cause = EndCause::kLoop);

/// The verdict of a run that failed before or outside the loop (no job to judge).
[[nodiscard]] Verdict failed_verdict(const std::string& why);

}  // namespace shakelab::jobs

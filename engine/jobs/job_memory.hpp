#pragma once
/// @file What a job needs in memory, stated before it is accepted (issue 11). Pure functions
/// of a job's inputs: the sizes below follow the code that builds, runs, post-processes and
/// archives a job (jobs::build_*_job, rt::Job::prepare, sysid::identify_from_record,
/// jobs::run_metrics, the archive's signal encoding), phase by phase, and the estimate is the
/// largest phase. tests/engine/jobs/test_job_memory.cpp holds the prepared job to the byte and
/// the peak to the measured high-water mark of a process running the job. Not real-time code.
#include <cstddef>
#include <string>

#include "engine/control/controller_config.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/job.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::jobs {

/// Bytes a job holds: on the loop (the prepared rt::Job) and at its peak.
struct MemoryEstimate {
  std::size_t job_bytes = 0;   ///< setpoints + recording of the prepared rt::Job
  std::size_t peak_bytes = 0;  ///< the most held at once, from preparation to archive
  std::string peak_phase;      ///< where that peak falls ("post-processing", "run metrics", ...)
};

/// Cycles the loop may run past the last setpoint (abort fade, centering, sensor ramps), which
/// Job::prepare sizes the recording for: rt::Job::max_cycles minus the setpoints.
[[nodiscard]] std::size_t settle_cycles(const rt::InterlockLimits& limits,
                                        const rt::StopParams& stop, double dt_s);

/// Bytes of the setpoints and recording buffers a prepared job holds (capacities).
[[nodiscard]] std::size_t prepared_job_bytes(const rt::Job& job);

/// An identification of `s` at control period dt_s: excitation and setpoints, the recording,
/// the record handed to post-processing, per-block spectra and least squares.
[[nodiscard]] MemoryEstimate identification_memory(const sysid::IdentificationSettings& s,
                                                   double dt_s, std::size_t settle_cycles);

/// The shape of a run, all a run's memory depends on.
struct RunShape {
  std::size_t reference_samples = 0;  ///< the played reference at dt_s (reference_summary.samples)
  std::size_t source_samples = 0;     ///< samples of a record or an open-loop drive as given
  control::ControllerKind kind = control::ControllerKind::kFlTvc;
  control::Variant variant = control::Variant::kImproved;
  int iterations = 1;  ///< classical method
  /// A conditioned record: its unconditioned copy at dt_s is held for the as-given figures.
  bool conditioned = false;
};

/// A run of `shape`: the reference (held twice by the orchestrator), drive computation and
/// setpoints, the recording, run metrics, classical iterations (two jobs alive at once), and
/// the signals encoded for the archive.
[[nodiscard]] MemoryEstimate run_memory(const RunShape& shape, double dt_s,
                                        std::size_t settle_cycles);

/// Building and summarising a spec's reference at creation: the record as given, its
/// resampling (band-limited, FFT) or the random reference's spectrum, and the drift-free
/// integration for the summary.
[[nodiscard]] MemoryEstimate reference_memory(std::size_t reference_samples,
                                              std::size_t source_samples, bool random);

/// "1.23 GiB", "456 MiB", "789 KiB", "12 B": for messages.
[[nodiscard]] std::string format_bytes(std::size_t bytes);

}  // namespace shakelab::jobs

#pragma once
/// @file One orchestration path for every job, single or multi-pass: a plan says which loop
/// passes a job takes (an identification; a run; the classical method's iterations) and how
/// each pass follows from the one before; an Executor (executor.hpp) runs the passes. The
/// service executes plans on its loop, `shakelab reproduce` in its own thread, with the same
/// code between the passes, so the two cannot disagree on a multi-pass job either. Off-line
/// code (allocates, FFTs); the passes themselves run the loop's cycle code.
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

#include "engine/jobs/executor.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/sysid/hydraulic_ls.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::jobs {

/// What the executing side may add to a plan, all optional.
struct PassHooks {
  /// Before pass `index` of `count` is executed: the job's on_start (plant setup), pacing.
  std::function<void(rt::Job& job, int index, int count)> prepare;
  /// Asked before every pass after the first: true ends the plan after the pass just run.
  std::function<bool()> stop_requested;
  /// After pass `index` came back (any status), before the next one is built.
  std::function<void(const rt::Job& job, int index)> finished;
};

// ---------------------------------------------------------------- identification

struct IdentificationPlan {
  sysid::IdentificationSettings settings;
  rt::InterlockLimits limits;
  sysid::HydraulicLsOptions least_squares;  ///< default: no regressor low-pass
  std::uint64_t job_id = 1;
};

/// The identification's pass did not complete (an interlock trip, an abort or a refusal).
class JobStopped : public std::runtime_error {
 public:
  explicit JobStopped(const rt::Job& job);
  rt::JobStatus status;
  rt::AbortInfo abort;
};

/// The excitation pass (Section 3.2.1) through the executor, then the post-processing of its
/// record (identify_from_record with `known`). Throws JobStopped when the pass did not
/// complete, std::invalid_argument on bad settings.
[[nodiscard]] sysid::IdentificationResult execute_identification(const IdentificationPlan& plan,
                                                                 const plant::PlantParams& known,
                                                                 Executor& executor,
                                                                 const PassHooks& hooks = {});

// ---------------------------------------------------------------- runs

struct RunPlan {
  RunInputs inputs;  ///< of the first pass; drive_v empty: from the IF
  /// Loop passes: the classical method's iterations (ControllerConfig::classical_iterations),
  /// 1 for every other controller.
  int passes = 1;
  std::uint64_t job_id = 1;
};

/// The plan of a run: its passes follow from the controller.
[[nodiscard]] RunPlan plan_run(RunInputs inputs, std::uint64_t job_id);

/// One pass's figures, over its tracking phase.
struct PassSummary {
  int index = 0;
  rt::JobStatus status = rt::JobStatus::kPending;
  RunMetrics metrics;
};

struct RunOutcome {
  std::unique_ptr<rt::Job> last;    ///< the final pass executed (the run's result)
  std::vector<PassSummary> passes;  ///< every pass executed, in order
};

/// Executes the passes: each is built by build_run_job, executed, and (classical) the next
/// drive follows from it by classical_next_drive(). The plan ends early after a pass that did
/// not complete or when hooks.stop_requested(). Throws std::invalid_argument on inconsistent
/// inputs.
[[nodiscard]] RunOutcome execute_run(const RunPlan& plan, const KnownPlant& known,
                                     const sysid::IdentificationResult* ident, Executor& executor,
                                     const PassHooks& hooks = {});

/// The classical method's next drive (Section 4.2, d(n+1) = d(n) + k IF (a_ref - a(n)))
/// from a finished pass of `in`: the error is taken against the reference as played (faded in
/// and out), so the fades are not mistaken for tracking error and pumped up pass after pass,
/// and both are divided by the level the drive was played at; the correction is convolved as
/// the variant's first drive is (circular for the paper's method, linear for the improved one),
/// so every pass applies the same inverse.
[[nodiscard]] std::vector<double> next_classical_drive(const rt::Job& finished, const RunInputs& in,
                                                       const sysid::IdentificationResult& ident,
                                                       double dt_s);

}  // namespace shakelab::jobs

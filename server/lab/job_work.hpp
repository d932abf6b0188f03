#pragma once
/// @file What the worker does with one ticket: read the request from the archive, make the
/// engine's plan of it (engine/jobs/plan: the same plans `shakelab reproduce` runs), execute it
/// through the scheduler's executor, archive the outcome. Worker thread only.
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/mapping.hpp"
#include "api/spec.hpp"
#include "engine/io/link_figures.hpp"
#include "engine/io/simulation_control.hpp"
#include "engine/jobs/plan.hpp"
#include "engine/jobs/reference.hpp"
#include "server/config/config.hpp"
#include "server/lab/archive_writer.hpp"
#include "server/lab/identification_cache.hpp"
#include "server/lab/job_scheduler.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

/// The metrics document of a finished run pass `m` of `done`: its figures, the whole record,
/// the stop, and its verdict against the spec's criteria (jobs::run_verdict: only a completed
/// run meeting every criterion passes). Logs the stop of an aborted pass with its cause.
/// `interrupted`: the abort was the server's shutdown.
[[nodiscard]] nlohmann::json judged_metrics(const char* kind, std::int64_t id,
                                            const api::SpecDocument& spec, const rt::Job& done,
                                            const jobs::RunMetrics& m, double dt_s,
                                            bool interrupted);
/// An abort of `done` that the server sent while shutting down (not an operator's).
[[nodiscard]] bool interrupted_by_shutdown(const rt::Job& done, const JobControl& control);
/// The fault a finished pass leaves the table in (a trip other than the operator's); `link`
/// (null on the simulator) words an io trip.
[[nodiscard]] std::optional<Fault> fault_of(rt::JobStatus status, const rt::AbortInfo& abort,
                                            const io::LinkMonitor* link);

class JobWork {
 public:
  /// `simulation` is null on a hardware plant (no noise options; admission refused them).
  /// `link` is the I/O link of a hardware plant (null on the simulator): trip texts use it.
  JobWork(const Config& cfg, storage::Archive& archive, IdentificationCache& identifications,
          io::SimulationControl* simulation, const io::LinkMonitor* link = nullptr)
      : cfg_(cfg),
        archive_(archive),
        writer_(archive, link),
        identifications_(identifications),
        simulation_(simulation),
        link_(link) {}

  JobEnd operator()(const JobTicket& t, JobControl& control);
  /// Archives a failure (an exception out of operator()).
  void fail(const JobTicket& t, const std::string& why);

 private:
  /// Every pass of a job: its plant setup and pacing, the scheduler's progress and abort.
  /// Pass `index` of a plan of `count` is pass first_pass + index of the job's `total`
  /// (total 0: count), so a run's pre-runs and its passes share one progress.
  jobs::PassHooks hooks(JobControl& control, io::NoiseSettings noise,
                        std::optional<rt::Pacing> pacing, int first_pass = 0, int total = 0) const;
  JobEnd identification(std::int64_t id, JobControl& control);
  JobEnd run(std::int64_t id, JobControl& control);
  /// What the pre-runs of a run share with it (server/lab/pre_runs.cpp).
  struct PreRunContext {
    std::int64_t run_id;
    const api::SpecDocument& spec;
    const sysid::IdentificationResult& ident;
    const std::vector<storage::RunRecord>& pre;
    io::NoiseSettings noise;
    std::optional<rt::Pacing> pacing;
    int passes;  ///< pre-runs + full-level passes, for the progress
  };
  /// Plays the pre-runs, refining in.fl_drive_n_s after each; archives each. Nullopt when all
  /// completed (in.level_scale is restored), else the end of the whole run, already archived
  /// (the full-level run is then not played).
  std::optional<JobEnd> pre_runs(const PreRunContext& c, jobs::RunInputs& in, JobControl& control,
                                 nlohmann::json& log);

  const Config& cfg_;
  storage::Archive& archive_;
  ArchiveWriter writer_;
  IdentificationCache& identifications_;
  io::SimulationControl* simulation_;
  const io::LinkMonitor* link_;
};

}  // namespace shakelab::server::lab

#pragma once
/// @file What the worker does with one ticket: read the request from the archive, make the
/// engine's plan of it (engine/jobs/plan: the same plans `shakelab reproduce` runs), execute it
/// through the scheduler's executor, archive the outcome. Worker thread only.
#include <optional>

#include "engine/io/link_figures.hpp"
#include "engine/io/simulation_control.hpp"
#include "engine/jobs/plan.hpp"
#include "server/config/config.hpp"
#include "server/lab/archive_writer.hpp"
#include "server/lab/identification_cache.hpp"
#include "server/lab/job_scheduler.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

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
  jobs::PassHooks hooks(JobControl& control, io::NoiseSettings noise,
                        std::optional<rt::Pacing> pacing) const;
  JobEnd identification(std::int64_t id, JobControl& control);
  JobEnd run(std::int64_t id, JobControl& control);

  const Config& cfg_;
  storage::Archive& archive_;
  ArchiveWriter writer_;
  IdentificationCache& identifications_;
  io::SimulationControl* simulation_;
  const io::LinkMonitor* link_;
};

}  // namespace shakelab::server::lab

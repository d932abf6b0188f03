#pragma once
/// @file What the worker does with one ticket: read the request from the archive, build the
/// engine's jobs, execute them through the scheduler's executor, post-process, archive the
/// outcome. Worker thread only.
#include "engine/io/simulation_control.hpp"
#include "server/config/config.hpp"
#include "server/lab/archive_writer.hpp"
#include "server/lab/identification_cache.hpp"
#include "server/lab/job_scheduler.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

class JobWork {
 public:
  /// `simulation` is null on a hardware plant (no noise options; admission refused them).
  JobWork(const Config& cfg, storage::Archive& archive, IdentificationCache& identifications,
          io::SimulationControl* simulation)
      : cfg_(cfg),
        archive_(archive),
        writer_(archive),
        identifications_(identifications),
        simulation_(simulation) {}

  JobEnd operator()(const JobTicket& t, JobControl& control);
  /// Archives a failure (an exception out of operator()).
  void fail(const JobTicket& t, const std::string& why);

 private:
  JobEnd identification(std::int64_t id, JobControl& control);
  JobEnd run(std::int64_t id, JobControl& control);

  const Config& cfg_;
  storage::Archive& archive_;
  ArchiveWriter writer_;
  IdentificationCache& identifications_;
  io::SimulationControl* simulation_;
};

}  // namespace shakelab::server::lab

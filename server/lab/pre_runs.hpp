#pragma once
/// @file Low-level pre-runs that refine the drive (issue 15), admission side: each pre-run is an
/// archived run whose request names its full-level run (`parent_run_id`); the worker plays them
/// inside the full-level run's job (JobWork::pre_runs). Any thread.
#include <cstdint>
#include <vector>

#include "api/run_request.hpp"
#include "api/spec.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

/// 422 for pre-runs the spec cannot have: not an FL / FL-TVC spec with a reference, or a
/// pre-run level not below the run's (`spec.level_db` is the run's level here).
void check_pre_runs(const api::SpecDocument& spec, const api::RunRequest& rq);
/// Archives the pre-runs of run `id` (queued, their own level, parent_run_id = id).
void insert_pre_runs(storage::Archive& archive, const storage::NewRun& run,
                     const api::RunRequest& rq, std::int64_t id);
/// The archived pre-runs of `run`, in the order they are played.
[[nodiscard]] std::vector<storage::RunRecord> pre_runs_of(storage::Archive& archive,
                                                          const storage::RunRecord& run);

}  // namespace shakelab::server::lab

#pragma once
/// @file The memory budget of a job (issue 11): every job states its memory before it is
/// accepted (engine/jobs/job_memory.hpp) and a request over `server.job_memory_budget_bytes`
/// is refused here, 422 naming the budget and the estimate. Not real-time code.
#include <cstddef>
#include <string>

#include "api/spec.hpp"
#include "engine/jobs/job_memory.hpp"

namespace shakelab::api {

/// 422 at `field` when `estimate.peak_bytes` exceeds `budget_bytes`; `what` names the job
/// ("this identification", "a run of this spec").
void check_memory_budget(const jobs::MemoryEstimate& estimate, std::size_t budget_bytes,
                         const std::string& field, const std::string& what);

/// The shape of a run of `spec` whose played reference has `reference_samples` samples (the
/// spec's reference_summary.samples; for an open-loop spec without a reference, its drive at
/// the control period).
[[nodiscard]] jobs::RunShape run_shape(const SpecDocument& spec, std::size_t reference_samples);

/// Samples of the played reference before it is built, for the budget of building it:
/// duration / dt (+1 for a sweep, which includes its end point; a record resampled from its
/// own period; an open-loop drive likewise).
[[nodiscard]] std::size_t expected_reference_samples(const SpecDocument& spec, double dt_s);

}  // namespace shakelab::api

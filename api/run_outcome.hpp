#pragma once
/// @file JSON of a run's metrics (CONTRACT.md "Run metrics"): its tracking figures, the whole
/// record, the stop that ended it early (issue 12) and the verdict. Serialises the engine's value
/// types directly: a new field of jobs::RunMetrics is one line here and one in the OpenAPI
/// document.
#include <nlohmann/json.hpp>

#include "api/spec.hpp"
#include "engine/jobs/run_metrics.hpp"
#include "engine/jobs/verdict.hpp"

namespace shakelab::api {

/// A run's metrics object: `{"accel_error_rms_m_s2", .., "band_rms_error_m_s2": [{"band_hz":
/// [lo, hi], "rms_m_s2"}], "record", "stop" (null when the run completed), "acceptance_passed":
/// null}`; add_outcome() then adds the verdict. NaN figures of a lost sensor are null.
[[nodiscard]] nlohmann::json to_json(const jobs::RunMetrics& m);
/// `{"duration_s", "peak_accel_m_s2", "peak_accel_true_m_s2" (simulator only, else null),
/// "peak_displacement_m", "peak_velocity_m_s", "valve_saturated_s"}`.
[[nodiscard]] nlohmann::json to_json(const jobs::RecordMetrics& r);
/// `{"reason", "detail", "started_s", "duration_s", "peak_accel_m_s2", "peak_velocity_m_s",
/// "final_displacement_m", "valve_saturated_s", ...}` (CONTRACT.md "Run metrics").
[[nodiscard]] nlohmann::json to_json(const jobs::StopMetrics& s);
/// `{"passed": true|false|null, "reasons": [..]}`.
[[nodiscard]] nlohmann::json to_json(const jobs::Verdict& v);

/// The criteria a run of `spec` is judged against (its acceptance block).
[[nodiscard]] jobs::Criteria criteria_of(const SpecDocument& spec);

/// Adds "acceptance" and "acceptance_passed" to a run's metrics object (to_json(RunMetrics)),
/// and "response_spectrum" / "psd" for the criteria evaluated (`{"passed": false, "error":
/// ".."}` for one that could not be).
void add_outcome(nlohmann::json& metrics, const jobs::Verdict& v);

/// Makes a metrics object of a run that did not complete read failed: acceptance_passed false,
/// and `why` as the reason when the record carries none (records archived before issue 12).
void never_passes(nlohmann::json& metrics, const std::string& why);

}  // namespace shakelab::api

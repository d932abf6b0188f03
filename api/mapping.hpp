#pragma once
/// @file JSON of the responses the server returns (CONTRACT.md): engine value types serialised
/// directly (to_json of rt::LoopStatsSnapshot, sysid results; a run's metrics in run_outcome.hpp),
/// one view struct for what the server assembles from several sources (the table's status: the
/// scheduler, the loop, the archive; specs, identifications and runs are written from their
/// archive records in server/lab/views.cpp; the list and signals routes read their query
/// parameters with api/query.hpp); telemetry message builders. Not real-time code (the
/// telemetry hub calls the builders on its own thread, never the loop).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/problem.hpp"
#include "api/query.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/loop_stats.hpp"
#include "engine/rt/pacing.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::api {

// ---------------------------------------------------------------- common
/// "stroke: value 0.1401, limit 0.14" (a sensor trip names its channel in brackets), the
/// abort_detail of runs and the detail of interlock events.
[[nodiscard]] std::string trip_detail(const rt::Trip& trip);

/// A job as the API names it: `{"type":"identification"|"run","id":N}` (rt::to_string).
struct JobRef {
  rt::JobKind kind = rt::JobKind::kRun;
  std::int64_t id = 0;
};
[[nodiscard]] nlohmann::json to_json(const std::optional<JobRef>& job);

/// `{"status":"ok","version":..,"plant":..}`.
[[nodiscard]] nlohmann::json health_to_json(std::string_view version, std::string_view plant);

/// `{"items":[..],"total":N,"limit":..,"offset":..}`.
[[nodiscard]] nlohmann::json list_to_json(nlohmann::json items, std::int64_t total,
                                          const Pagination& page);

// ---------------------------------------------------------------- table
/// Loop figures (issue 6): `{"cycles", "paced_cycles", "compute_us": {"p50", "p99", "p999",
/// "max"}, "lateness_us": {..}, "overruns", "longest_overrun_burst"}`, in microseconds.
[[nodiscard]] nlohmann::json to_json(const rt::LoopStatsSnapshot& loop);

struct FaultView {
  std::string reason;  ///< stroke | velocity | pressure | saturation | rms_error | sensor |
                       ///< deadline | operator
  std::string detail;
  std::string at;  ///< RFC 3339
};

struct CurrentJobView {
  JobRef job;
  double progress = 0.0;  ///< 0..1
  double elapsed_s = 0.0;
};

struct TableView {
  std::string state = "idle";  ///< idle | identifying | running | fault
  std::string plant = "simulated";
  rt::Pacing pace = rt::Pacing::kFast;
  std::optional<CurrentJobView> current_job;
  std::optional<std::int64_t> approved_identification_id;
  std::optional<FaultView> fault;
  std::optional<rt::LoopStatsSnapshot> loop;  ///< null until the loop has run
};
[[nodiscard]] nlohmann::json to_json(const TableView& table);

// ---------------------------------------------------------------- specs
// A spec's JSON is written by the server from its archive record (server/lab/views.cpp): the
// normalised document (to_json(SpecDocument)) and reference summary it stored, strip_bulky()
// (spec.hpp) for listings. No view struct copies the record field by field.

// ---------------------------------------------------------------- identifications
// An identification's JSON is written by the server from its archive record; its results
// serialise the engine's value types: identification_quality_json() and
// to_json(HydraulicEstimate).

/// The `quality` object: the coherence figures of `q`, the fit's condition number and relative
/// residual from `h` (null when there is none), and quality_details_json(q).
[[nodiscard]] nlohmann::json identification_quality_json(const sysid::IdentificationQuality& q,
                                                         const sysid::HydraulicEstimate* h);
/// The issue-19 part of an identification's quality: estimator used and why, Hv's noise ratio,
/// the noise floor per channel (null when none was measured), per-band SNR and the excitation's
/// figures. The archive stores the same object; quality_details_from_json() reads it back
/// (missing keys keep their defaults, so older records load).
[[nodiscard]] nlohmann::json quality_details_json(const sysid::IdentificationQuality& q);
void quality_details_from_json(const nlohmann::json& j, sysid::IdentificationQuality& q);
/// hydraulic_parameters object (flow_gain also normalised by the spool gain, as model.md).
[[nodiscard]] nlohmann::json to_json(const sysid::HydraulicEstimate& h);

/// GET /identifications/{id}/frf: every `decimate`-th bin (>= 1) of the force response and of
/// the voltage response (which may be empty: then `voltage_frf` is null). Complex values as
/// separate re/im arrays. std::invalid_argument for decimate < 1.
[[nodiscard]] nlohmann::json frf_to_json(const sysid::FrequencyResponse& force,
                                         const sysid::FrequencyResponse& voltage, int decimate);

// ---------------------------------------------------------------- runs
// A run's JSON is written by the server from its archive record (server/lab/views.cpp) and its
// metrics by run_outcome.hpp from jobs::RunMetrics: no view struct copies them field by field.

// ---------------------------------------------------------------- signals
/// Named sampled histories sharing one dt_s.
struct SignalSet {
  double dt_s = 1e-4;
  std::vector<std::pair<std::string, std::vector<double>>> signals;
};
/// `{"dt_s": dt*decimate, "names":[..], "samples": n, "signals":{"a":[..],..}}`: sample k*decimate
/// of each signal, k = 0, 1, ... (plain decimation: the archive already holds band-limited
/// signals; telemetry uses the same rule so frames concatenate to this). A name "t" yields the
/// time vector. std::invalid_argument for decimate < 1 or unequal lengths.
[[nodiscard]] nlohmann::json signals_to_json(const SignalSet& set,
                                             const std::vector<std::string>& names, int decimate);
/// CSV with header `t_s,<names>` and one row per kept sample, values with 17 significant
/// digits (round-trip exact).
[[nodiscard]] std::string signals_to_csv(const SignalSet& set,
                                         const std::vector<std::string>& names, int decimate);

// ---------------------------------------------------------------- telemetry (issue 6)
[[nodiscard]] nlohmann::json telemetry_hello(double rate_hz, double frame_rate_hz);

// Frames are built by the telemetry hub (server/telemetry/hub.cpp), once per decimation factor.
[[nodiscard]] nlohmann::json telemetry_state(std::string_view state,
                                             const std::optional<JobRef>& job);

struct TelemetryEventView {
  std::string event;  ///< job_started | job_finished | interlock_trip | fault_cleared
  std::optional<JobRef> job;
  std::optional<std::string> reason;
  std::optional<std::string> detail;
  double t_s = 0.0;
};
[[nodiscard]] nlohmann::json telemetry_event(const TelemetryEventView& event);

/// Client -> server text `{"rate_hz": R}`: returns R, or throws ApiError 422 (field "/rate_hz")
/// for anything but 0 < R <= max_rate_hz (400 for malformed JSON).
[[nodiscard]] double parse_telemetry_client_message(std::string_view text, double max_rate_hz);
/// The answer to a client message: `{"type":"rate","rate_hz":R}` with the rate now in effect.
[[nodiscard]] nlohmann::json telemetry_rate(double rate_hz);
/// The answer to an invalid client message: `{"type":"error","problem":{...RFC 7807...}}`.
[[nodiscard]] nlohmann::json telemetry_error(const Problem& problem);

}  // namespace shakelab::api

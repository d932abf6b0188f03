#pragma once
/// @file JSON of the responses the server returns (CONTRACT.md), built from plain view structs
/// the server fills from storage records and engine objects (the list and signals routes read
/// their query parameters with api/query.hpp); telemetry message builders. Not real-time code (the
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
/// Loop timing figures (issue 6). Microseconds.
struct LoopFiguresView {
  std::uint64_t cycles = 0;
  double compute_us_p50 = 0, compute_us_p99 = 0, compute_us_p999 = 0, compute_us_max = 0;
  double lateness_us_p50 = 0, lateness_us_p99 = 0, lateness_us_p999 = 0, lateness_us_max = 0;
  std::uint64_t overruns = 0;
  std::uint64_t longest_overrun_burst = 0;
};
[[nodiscard]] nlohmann::json to_json(const LoopFiguresView& loop);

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
  std::string pace = "fast";
  std::optional<CurrentJobView> current_job;
  std::optional<std::int64_t> approved_identification_id;
  std::optional<FaultView> fault;
  std::optional<LoopFiguresView> loop;  ///< null until the loop has run
};
[[nodiscard]] nlohmann::json to_json(const TableView& table);

// ---------------------------------------------------------------- specs
struct SpecView {
  std::int64_t id = 0;
  std::string name;
  std::string created_at;
  std::string created_by;
  nlohmann::json spec;               ///< normalised spec JSON (to_json(SpecDocument))
  nlohmann::json reference_summary;  ///< to_json(ReferenceSummary) or null
};
/// `{"id","status":"created","name","created_at","created_by","spec","reference_summary"}`;
/// `bulky = false` strips record samples / drive samples (listings).
[[nodiscard]] nlohmann::json to_json(const SpecView& spec, bool bulky = true);

// ---------------------------------------------------------------- identifications
struct ApprovalView {
  std::string approved_by;
  std::string approved_at;
  std::optional<std::string> superseded_at;
};

struct IdentificationView {
  std::int64_t id = 0;
  std::string status = "queued";  ///< queued | running | completed | failed | interrupted
  std::string created_at;
  std::optional<std::string> started_at;
  std::optional<std::string> finished_at;
  std::string created_by;
  nlohmann::json request;  ///< to_json(IdentificationRequest)
  bool approved = false;
  std::vector<ApprovalView> approvals;
  std::optional<sysid::HydraulicEstimate> hydraulics;   ///< completed only
  std::optional<sysid::IdentificationQuality> quality;  ///< completed only
  double progress = 0.0;
  std::optional<std::string> error;
};
[[nodiscard]] nlohmann::json to_json(const IdentificationView& ident);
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
struct BandErrorView {
  double band_lo_hz = 0.0;
  double band_hi_hz = 0.0;
  double rms_m_s2 = 0.0;
};

struct RunMetricsView {
  double accel_error_rms_m_s2 = 0.0;
  double accel_error_peak_m_s2 = 0.0;
  double accel_error_rms_rel = 0.0;  ///< rms(err) / rms(aref)
  std::optional<double>
      accel_error_rms_true_m_s2;  ///< against the simulator's truth; null on hardware
  double peak_displacement_m = 0.0;
  double peak_velocity_m_s = 0.0;
  double peak_accel_m_s2 = 0.0;
  double reference_peak_accel_m_s2 = 0.0;
  double duration_s = 0.0;
  std::vector<BandErrorView> band_rms_error;
  std::optional<bool> acceptance_passed;  ///< null when the spec has no acceptance threshold
  /// Issue 19: against the reference as the user gave it (level applied; a conditioned record
  /// before its conditioning), its true figure (null on hardware), against a conditioned
  /// record as conditioned (null for any other reference), the rms difference between the
  /// given and the played reference, and whether (and why) they differ.
  double accel_error_rms_given_m_s2 = 0.0;
  std::optional<double> accel_error_rms_given_true_m_s2;
  std::optional<double> accel_error_rms_conditioned_m_s2;
  double reference_difference_rms_m_s2 = 0.0;
  bool reference_as_given = true;
  std::string reference_reason;
};
[[nodiscard]] nlohmann::json to_json(const RunMetricsView& metrics);

struct RunView {
  std::int64_t id = 0;
  std::string status = "queued";  ///< queued | running | completed | aborted | failed | interrupted
  std::int64_t spec_id = 0;
  std::optional<std::int64_t> identification_id;
  double level_db = 0.0;
  std::string created_at;
  std::optional<std::string> started_at;
  std::optional<std::string> finished_at;
  std::string created_by;
  nlohmann::json request;  ///< to_json(RunRequest)
  double progress = 0.0;
  std::optional<RunMetricsView> metrics;
  std::optional<std::string> abort_reason;
  std::optional<std::string> abort_detail;
  std::optional<double> abort_time_s;
  std::optional<std::string> error;  ///< failed runs
};
[[nodiscard]] nlohmann::json to_json(const RunView& run);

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

struct TelemetryFrameView {
  std::uint64_t seq = 0;
  double t0_s = 0.0;
  double dt_s = 1e-3;
  std::optional<JobRef> job;
  std::uint64_t dropped = 0;  ///< frames this client lost since the previous frame it received
  std::vector<std::pair<std::string, std::vector<double>>>
      samples;  ///< aref, a, err, x, dp, ysp, u
  std::optional<double> rms_error_m_s2;
  std::string state;
};
[[nodiscard]] nlohmann::json telemetry_frame(const TelemetryFrameView& frame);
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

#include "api/openapi.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>

namespace shakelab::api {
namespace {

using nlohmann::json;

json ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }

json num(const std::string& description) {
  return {{"type", "number"}, {"description", description}};
}
json num_range(const std::string& description, std::optional<double> min, bool min_excl,
               std::optional<double> max, bool max_excl = false) {
  json j = num(description);
  if (min) {
    j["minimum"] = *min;
    if (min_excl) j["exclusiveMinimum"] = true;
  }
  if (max) {
    j["maximum"] = *max;
    if (max_excl) j["exclusiveMaximum"] = true;
  }
  return j;
}
// OpenAPI 3.0 ignores siblings of $ref, so a nullable reference goes through allOf.
json nullable(json j) {
  if (j.contains("$ref")) j = {{"allOf", json::array({j})}};
  j["nullable"] = true;
  return j;
}
json str_enum(std::initializer_list<const char*> values, const std::string& description) {
  json e = json::array();
  for (auto v : values) e.push_back(v);
  return {{"type", "string"}, {"enum", e}, {"description", description}};
}
json num_array(const std::string& description) {
  return {{"type", "array"}, {"items", {{"type", "number"}}}, {"description", description}};
}
json band(const std::string& description) {
  return {{"type", "array"},
          {"items", {{"type", "number"}, {"minimum", 0}, {"exclusiveMinimum", true}}},
          {"minItems", 2},
          {"maxItems", 2},
          {"description", description}};
}
json object(json properties, std::vector<std::string> required, bool closed = true) {
  json j = {{"type", "object"}, {"properties", std::move(properties)}};
  if (!required.empty()) j["required"] = required;
  if (closed) j["additionalProperties"] = false;
  return j;
}

json schemas() {
  json s;
  s["FieldError"] = object({{"field",
                             {{"type", "string"},
                              {"description",
                               "JSON Pointer into "
                               "the body, or query.<name>"}}},
                            {"message", {{"type", "string"}}}},
                           {"field", "message"});
  s["Problem"] =
      object({{"type",
               {{"type", "string"},
                {"format", "uri"},
                {"example", "https://shakelab.dev/problems/validation"}}},
              {"title", {{"type", "string"}}},
              {"status", {{"type", "integer"}}},
              {"detail", {{"type", "string"}}},
              {"instance", {{"type", "string"}}},
              {"allow", {{"type", "string"}, {"description", "405 only: the allowed methods"}}},
              {"errors", {{"type", "array"}, {"items", ref("FieldError")}}}},
             {"type", "title", "status", "detail"}, false);
  s["Problem"]["description"] =
      "RFC 7807. type slugs: malformed-json 400, bad-request 400, unauthorized 401, forbidden "
      "403, not-found 404, method-not-allowed 405, conflict 409, payload-too-large 413, "
      "unsupported-media-type 415, validation 422, internal 500.";

  // ---- specification (parse_spec)
  s["RandomReference"] = object(
      {{"kind", str_enum({"random"}, "band-limited gaussian random acceleration")},
       {"band_hz", band("[low, high] Hz, increasing, below the Nyquist frequency 1/(2 dt)")},
       {"duration_s", num_range("s, at most 600", 0, true, 600)},
       {"peak_accel_m_s2", num_range("peak |a|; exactly one of peak_accel_m_s2, rms_accel_m_s2", 0,
                                     true, std::nullopt)},
       {"rms_accel_m_s2", num_range("rms of a; exactly one of peak_accel_m_s2, rms_accel_m_s2", 0,
                                    true, std::nullopt)},
       {"seed", {{"type", "integer"}, {"minimum", 0}, {"default", 1}}},
       {"window", str_enum({"hann", "tukey", "none"}, "taper of the record ends; default hann")}},
      {"kind", "band_hz", "duration_s"});
  // Exactly one of peak/rms: oneOf of the two required sets (the parser's rule).
  s["RandomReference"]["oneOf"] =
      json::array({{{"required", {"peak_accel_m_s2"}}}, {{"required", {"rms_accel_m_s2"}}}});
  s["RandomReference"]["x-conditionally-required"] = {"peak_accel_m_s2", "rms_accel_m_s2"};
  s["RandomReference"]["example"] = {{"kind", "random"}, {"band_hz", {1, 80}},
                                     {"duration_s", 20}, {"peak_accel_m_s2", 25},
                                     {"seed", 1},        {"window", "hann"}};
  s["SineSweepReference"] =
      object({{"kind", str_enum({"sine_sweep"}, "constant-amplitude acceleration sweep")},
              {"f0_hz", num_range("start frequency, below Nyquist", 0, true, std::nullopt)},
              {"f1_hz", num_range("end frequency, below Nyquist, != f0_hz", 0, true, std::nullopt)},
              {"duration_s", num_range("s, at most 600", 0, true, 600)},
              {"amplitude_m_s2", num_range("acceleration amplitude", 0, true, std::nullopt)},
              {"sweep", str_enum({"log", "linear"}, "default log")}},
             {"kind", "f0_hz", "f1_hz", "duration_s", "amplitude_m_s2"});
  s["SineSweepReference"]["example"] = {{"kind", "sine_sweep"}, {"f0_hz", 1},
                                        {"f1_hz", 80},          {"duration_s", 20},
                                        {"amplitude_m_s2", 5},  {"sweep", "log"}};
  s["RecordConditioning"] =
      object({{"mode", str_enum({"none", "auto"},
                                "none (default): played as given; auto: baseline, "
                                "zero-phase high-pass, rest-to-rest tapers")},
              {"baseline", str_enum({"none", "linear", "quadratic"},
                                    "polynomial fitted to the displacement drift; default linear")},
              {"highpass_hz",
               {{"oneOf",
                 {num_range("corner of the zero-phase order-4 Butterworth^2 high-pass, below the "
                            "record's Nyquist frequency",
                            0, true, std::nullopt),
                  str_enum({"auto"},
                           "the lowest corner keeping the conditioned peaks inside the "
                           "table's stroke and velocity limits with the configured margin")}},
                {"description", "default auto"}}},
              {"taper_s",
               num_range("rest-to-rest taper at each end, s; at most half the record; default 1", 0,
                         true, std::nullopt)}},
             {});
  s["RecordSamplesReference"] =
      object({{"kind", str_enum({"record"}, "recorded acceleration")},
              {"format", str_enum({"samples"}, "default samples")},
              {"dt_s", num_range("sample period of accel_m_s2, s", 1e-6, false, 1.0)},
              {"accel_m_s2",
               [] {
                 json j = num_array("finite samples, m/s^2 (before scale); duration at most 600 s");
                 j["minItems"] = 4;
                 return j;
               }()},
              {"scale", num_range("factor on the samples; default 1", 0, true, std::nullopt)},
              {"conditioning", ref("RecordConditioning")}},
             {"kind", "dt_s", "accel_m_s2"});
  s["RecordSamplesReference"]["example"] = {
      {"kind", "record"}, {"dt_s", 0.005}, {"accel_m_s2", {0.0, 0.5, -0.25, 0.0}}, {"scale", 1.0}};
  s["RecordAt2Reference"] =
      object({{"kind", str_enum({"record"}, "recorded acceleration")},
              {"format", str_enum({"at2"}, "PEER NGA .AT2 text, either header form, values in g")},
              {"text", {{"type", "string"}, {"description", "the whole .AT2 file"}}},
              {"scale", num_range("factor on the record; default 1", 0, true, std::nullopt)},
              {"conditioning", ref("RecordConditioning")}},
             {"kind", "format", "text"});
  s["RecordAt2Reference"]["example"] = {
      {"kind", "record"},
      {"format", "at2"},
      {"text",
       "PEER NGA STRONG MOTION DATABASE RECORD\nExample\nACCELERATION TIME SERIES IN UNITS OF "
       "G\nNPTS=      4, DT=   .0100 SEC\n  0.0 0.01 -0.01 0.0\n"},
      {"scale", 1.0}};
  s["Reference"] = {{"oneOf",
                     {ref("RandomReference"), ref("SineSweepReference"),
                      ref("RecordSamplesReference"), ref("RecordAt2Reference")}},
                    {"description",
                     "selected by kind (and format for records); the reference "
                     "is optional for an open_loop controller"}};
  s["TvcGains"] = object({{"kd", num_range("V/m (Eq 24); default from config", 0, false, 100)},
                          {"kv", num_range("V/(m/s)", 0, false, 100)},
                          {"ka", num_range("V/(m/s^2)", 0, false, 100)}},
                         {});
  s["FlTvcController"] = object(
      {{"kind", str_enum({"fl_tvc"}, "feedback linearization + IF drive + parallel TVC")},
       {"variant", str_enum({"paper", "improved"}, "default from config")},
       {"tvc_gains", ref("TvcGains")},
       {"velocity_crossover_hz",
        num_range("complementary filter of x and a, at most 1 % of the control rate (100 Hz at "
                  "10 kHz); default from config",
                  0, true, std::nullopt)}},
      {"kind"});
  s["FlTvcController"]["example"] = {{"kind", "fl_tvc"},
                                     {"variant", "paper"},
                                     {"tvc_gains", {{"kd", 1}, {"kv", 0.5}, {"ka", 0.25}}}};
  s["FlController"] = object({{"kind", str_enum({"fl"}, "feedback linearization, no TVC")},
                              {"variant", str_enum({"paper", "improved"}, "default from config")}},
                             {"kind"});
  s["FlController"]["example"] = {{"kind", "fl"}, {"variant", "improved"}};
  s["ClassicalController"] = object(
      {{"kind", str_enum({"classical"}, "voltage drive from the voltage IF, iterated")},
       {"iterations", {{"type", "integer"}, {"minimum", 1}, {"maximum", 20}, {"default", 1}}},
       {"gain",
        num_range("k of d(n+1) = d(n) + k IF e(n) (2 diverges); default 0.5", 0, true, 2, true)}},
      {"kind"});
  s["ClassicalController"]["example"] = {{"kind", "classical"}, {"iterations", 1}, {"gain", 0.5}};
  s["OpenLoopDrive"] =
      object({{"dt_s", num_range("sample period of samples_v, s", 1e-6, false, 1.0)},
              {"samples_v",
               [] {
                 json j = num_array("servovalve voltage, each within the valve limit (+/-10 V)");
                 j["minItems"] = 4;
                 j["items"] = {{"type", "number"}, {"minimum", -10}, {"maximum", 10}};
                 return j;
               }()}},
             {"dt_s", "samples_v"});
  s["OpenLoopController"] =
      object({{"kind", str_enum({"open_loop"}, "plays a servovalve voltage record as is")},
              {"drive", ref("OpenLoopDrive")}},
             {"kind", "drive"});
  s["OpenLoopController"]["example"] = {
      {"kind", "open_loop"},
      {"drive", {{"dt_s", 0.0001}, {"samples_v", {0.0, 0.01, 0.02, 0.01, 0.0}}}}};
  s["Controller"] = {{"oneOf",
                      {ref("FlTvcController"), ref("FlController"), ref("ClassicalController"),
                       ref("OpenLoopController")}},
                     {"description", "selected by kind"}};
  s["Acceptance"] =
      object({{"accel_error_rms_m_s2",
               nullable(num_range("run passes at or below this RMS error", 0, true, std::nullopt))},
              {"abort_accel_error_rms_m_s2",
               nullable(num_range("sliding-window RMS error above this aborts; >= the acceptance",
                                  0, true, std::nullopt))}},
             {});
  s["Spec"] = object({{"name", {{"type", "string"}, {"minLength", 1}, {"maxLength", 200}}},
                      {"description", {{"type", "string"}}},
                      {"reference", nullable(ref("Reference"))},
                      {"controller", ref("Controller")},
                      {"acceptance", ref("Acceptance")},
                      {"level_db", num_range("dB on the reference; default 0", -40, false, 12)}},
                     {"name", "controller"});
  s["Spec"]["description"] = "reference is required unless controller.kind is open_loop";
  s["Spec"]["x-conditionally-required"] = {"reference"};
  s["Spec"]["example"] = {
      {"name", "paper-random"},
      {"reference", s["RandomReference"]["example"]},
      {"controller", s["FlTvcController"]["example"]},
      {"acceptance", {{"accel_error_rms_m_s2", 0.2}, {"abort_accel_error_rms_m_s2", 2.0}}},
      {"level_db", 0}};
  s["ReferenceSummary"] = object({{"duration_s", num("s")},
                                  {"dt_s", num("s")},
                                  {"samples", {{"type", "integer"}}},
                                  {"peak_accel_m_s2", num("")},
                                  {"rms_accel_m_s2", num("")},
                                  {"peak_velocity_m_s", num("")},
                                  {"peak_displacement_m", num("")},
                                  {"conditioning", ref("ConditioningSummary")}},
                                 {}, false);
  s["ConditioningSummary"] = object(
      {{"mode", str_enum({"none", "auto"}, "")},
       {"baseline", str_enum({"none", "linear", "quadratic"}, "")},
       {"taper_s", num("s")},
       {"highpass_auto", {{"type", "boolean"}}},
       {"highpass_fits", {{"type", "boolean"}, {"description", "auto: a corner up to 5 Hz fits"}}},
       {"highpass_hz", num("corner used")},
       {"rms_accel_change_rel", num("rms(conditioned)/rms(given) - 1")},
       {"accel_difference_rms_rel", num("rms(conditioned - given)/rms(given)")},
       {"spectrum_change_max_rel",
        num("largest |Sa_c/Sa_o - 1| of the 5 %-damped pseudo-acceleration above 2 x corner")},
       {"spectrum_change_at_hz", num("where it is")},
       {"original", {{"type", "object"}, {"description", "peaks of the record as given"}}}},
      {}, false);
  s["SpecResource"] =
      object({{"id", {{"type", "integer"}}},
              {"status", str_enum({"created"}, "")},
              {"name", {{"type", "string"}}},
              {"created_at", {{"type", "string"}, {"format", "date-time"}}},
              {"created_by", {{"type", "string"}}},
              {"spec", ref("Spec")},
              {"table_name",
               {{"type", "string"}, {"description", "the shake table (server) that made it"}}},
              {"reference_summary", nullable(ref("ReferenceSummary"))}},
             {"id", "status", "name", "created_at", "spec"}, false);
  s["SpecResource"]["description"] =
      "spec is the normalised body: every default filled in. In listings the record samples, "
      "AT2 text and drive samples are replaced by their counts.";

  // ---- identification (parse_identification_request)
  s["Simulation"] = object({{"noise", {{"type", "boolean"}, {"default", false}}},
                            {"seed", {{"type", "integer"}, {"minimum", 0}, {"default", 1}}}},
                           {});
  s["Simulation"]["description"] = "simulated plant only (409 on hardware)";
  s["IdentificationRequest"] =
      object({{"blocks", {{"type", "integer"}, {"minimum", 1}, {"maximum", 64}}},
              {"block_duration_s", num_range("s", 0, true, 120)},
              {"band_hz", band("[low, high] Hz, increasing, below Nyquist")},
              {"amplitude_v", num_range("peak |u| of the excitation, V", 0, true, 1)},
              {"estimator", str_enum({"h1", "h2", "hv"}, "")},
              {"duty_cycle", num_range("excited fraction of each block", 0, true, 1)},
              {"coherence_floor",
               num_range("IF bins below this coherence are unreliable", 0, false, 1, true)},
              {"seed", {{"type", "integer"}, {"minimum", 0}, {"description", "excitation seed"}}},
              {"simulation", ref("Simulation")}},
             {});
  s["IdentificationRequest"]["description"] = "every field optional; defaults from the config";
  s["IdentificationRequest"]["example"] = {{"blocks", 16},
                                           {"block_duration_s", 20},
                                           {"band_hz", {0.1, 100}},
                                           {"amplitude_v", 0.02},
                                           {"estimator", "h1"},
                                           {"duty_cycle", 0.5},
                                           {"simulation", {{"noise", false}, {"seed", 1}}}};
  s["Approval"] =
      object({{"approved_by", {{"type", "string"}}},
              {"approved_at", {{"type", "string"}, {"format", "date-time"}}},
              {"superseded_at", nullable({{"type", "string"}, {"format", "date-time"}})}},
             {}, false);
  s["HydraulicParameters"] = object({{"area_m2", num("Aw")},
                                     {"bulk_modulus_pa", num("beta")},
                                     {"flow_gain_m2_s_pa05", num("g = Cd K_sp sqrt(2/rho)")},
                                     {"flow_gain_normalised", num("g x 1.8 mm (Table 2)")},
                                     {"rod_damping_ns_m", num("Cp")},
                                     {"rod_mass_kg", num("mp")},
                                     {"spool_gain_m_v", num("C_sp")},
                                     {"spool_time_constant_s", num("tau_sp")}},
                                    {}, false);
  s["Quality"] = object({{"min_coherence_in_band", num("")},
                         {"mean_coherence_in_band", num("")},
                         {"low_coherence_bins", {{"type", "integer"}}},
                         {"band_hz", num_array("")},
                         {"condition_number", nullable(num(""))},
                         {"fit_residual_rel", nullable(num(""))}},
                        {}, false);
  const json ident_status =
      str_enum({"queued", "running", "completed", "aborted", "failed", "interrupted"}, "");
  s["Identification"] =
      object({{"id", {{"type", "integer"}}},
              {"status", ident_status},
              {"created_at", {{"type", "string"}, {"format", "date-time"}}},
              {"started_at", nullable({{"type", "string"}, {"format", "date-time"}})},
              {"finished_at", nullable({{"type", "string"}, {"format", "date-time"}})},
              {"created_by", {{"type", "string"}}},
              {"request", ref("IdentificationRequest")},
              {"table_name",
               {{"type", "string"}, {"description", "the shake table (server) that made it"}}},
              {"progress", num_range("", 0, false, 1)},
              {"approved", {{"type", "boolean"}}},
              {"approvals", {{"type", "array"}, {"items", ref("Approval")}}},
              {"hydraulic_parameters", nullable(ref("HydraulicParameters"))},
              {"quality", nullable(ref("Quality"))},
              {"error", nullable({{"type", "string"}})}},
             {"id", "status"}, false);
  const json complex = object({{"re", num_array("")}, {"im", num_array("")}}, {"re", "im"}, false);
  s["Complex"] = complex;
  s["Frf"] = object({{"freq_hz", num_array("Hz")},
                     {"decimate", {{"type", "integer"}}},
                     {"af", ref("Complex")},
                     {"frf", ref("Complex")},
                     {"if", ref("Complex")},
                     {"coherence", num_array("0..1")},
                     {"voltage_frf", nullable(ref("Complex"))},
                     {"voltage_freq_hz", num_array("Hz")},
                     {"units", {{"type", "object"}}}},
                    {"freq_hz", "af", "frf", "if", "coherence"}, false);
  s["Frf"]["description"] = "complex values as separate re/im arrays; units in `units`";

  // ---- runs (parse_run_request)
  s["RunRequest"] = object(
      {{"spec_id", {{"type", "integer"}, {"minimum", 1}}},
       {"identification_id",
        {{"type", "integer"}, {"minimum", 1}, {"description", "default: the approved one"}}},
       {"simulation", ref("Simulation")},
       {"pace", str_enum({"fast", "realtime"}, "default: the server's pace")},
       {"level_db",
        num_range("level of this run, dB; default the spec's level_db", -40, false, 12)},
       {"pre_runs",
        {{"type", "array"},
         {"maxItems", 4},
         {"items", object({{"level_db", num_range("dB, below the run's level", -40, false, 12)}},
                          {"level_db"})},
         {"description", "low-level runs that refine an FL drive first, in order"}}},
       {"parent_run_id",
        {{"type", "integer"}, {"readOnly", true}, {"description", "set on pre-runs"}}}},
      {"spec_id"});
  s["RunRequest"]["example"] = {{"spec_id", 1}, {"simulation", {{"noise", false}, {"seed", 1}}}};
  s["BandError"] = object({{"band_hz", num_array("")}, {"rms_m_s2", num("")}}, {}, false);
  s["RunMetrics"] =
      object({{"accel_error_rms_m_s2", num("")},
              {"accel_error_peak_m_s2", num("")},
              {"accel_error_rms_rel", num("rms(err)/rms(aref)")},
              {"accel_error_rms_true_m_s2",
               nullable(num("rms(aref - a_true), the simulator's true table acceleration"))},
              {"peak_displacement_m", num("")},
              {"peak_velocity_m_s", num("")},
              {"peak_accel_m_s2", num("")},
              {"reference_peak_accel_m_s2", num("")},
              {"duration_s", num("")},
              {"band_rms_error_m_s2", {{"type", "array"}, {"items", ref("BandError")}}},
              {"acceptance_passed",
               nullable({{"type", "boolean"},
                         {"description", "true only for a completed run meeting every criterion"}})},
              {"acceptance", ref("Verdict")},
              {"record", ref("RecordMetrics")},
              {"stop", nullable(ref("StopMetrics"))},
              {"response_spectrum",
               {{"type", "object"},
                {"description",
                 "TRS of the measured acceleration against the RRS: freq_hz, required, achieved, "
                 "ratio_min, ratio_max, passed"}}},
              {"psd",
               {{"type", "object"},
                {"description",
                 "Welch PSDs per line: freq_hz, reference, measured, worst_db, "
                 "worst_freq_hz, passed"}}},
              {"pre_runs",
               {{"type", "array"},
                {"items", {{"type", "object"}}},
                {"description", "run_id, level_db, status, accel_error_rms_m_s2, refinement"}}},
              {"parent_run_id", {{"type", "integer"}}},
              {"iterations", {{"type", "array"}, {"items", {{"type", "object"}}}}}},
             {"accel_error_rms_m_s2"}, false);
  s["Verdict"] = object({{"passed", nullable({{"type", "boolean"}})},
                         {"reasons", {{"type", "array"}, {"items", {{"type", "string"}}}}}},
                        {"passed", "reasons"}, false);
  s["RecordMetrics"] = object({{"duration_s", num("whole record, stop included")},
                               {"peak_accel_m_s2", nullable(num("measured"))},
                               {"peak_accel_true_m_s2", nullable(num("simulator's truth"))},
                               {"peak_displacement_m", nullable(num(""))},
                               {"peak_velocity_m_s", nullable(num(""))},
                               {"valve_saturated_s", num("")}},
                              {}, false);
  s["StopMetrics"] = object(
      {{"reason", {{"type", "string"}}},
       {"detail", {{"type", "string"}}},
       {"started_s", num("plant time of the trip")},
       {"duration_s", num("")},
       {"peak_accel_m_s2", nullable(num("peak |a| over the stop, faded reference included"))},
       {"peak_accel_true_m_s2", nullable(num(""))},
       {"peak_stop_accel_m_s2", nullable(num("peak |a - faded aref|: what the stop added"))},
       {"peak_stop_accel_true_m_s2", nullable(num(""))},
       {"peak_velocity_m_s", nullable(num(""))},
       {"final_displacement_m", nullable(num(""))},
       {"valve_saturated_s", num("")},
       {"planned_decel_m_s2", num("")},
       {"fit", {{"type", "string"}}},
       {"mode", {{"type", "string"}}},
       {"above_limit", {{"type", "boolean"}}},
       {"settled", {{"type", "boolean"}}}},
      {"reason", "started_s", "duration_s", "peak_accel_m_s2", "peak_velocity_m_s",
       "final_displacement_m", "valve_saturated_s"},
      false);
  s["Run"] = object(
      {{"id", {{"type", "integer"}}},
       {"status",
        str_enum({"queued", "running", "completed", "aborted", "failed", "interrupted"}, "")},
       {"spec_id", {{"type", "integer"}}},
       {"identification_id", nullable({{"type", "integer"}})},
       {"level_db", num("")},
       {"created_at", {{"type", "string"}, {"format", "date-time"}}},
       {"started_at", nullable({{"type", "string"}, {"format", "date-time"}})},
       {"finished_at", nullable({{"type", "string"}, {"format", "date-time"}})},
       {"created_by", {{"type", "string"}}},
       {"request", ref("RunRequest")},
       {"progress", num_range("", 0, false, 1)},
       {"metrics", nullable(ref("RunMetrics"))},
       {"abort_reason", nullable(str_enum({"stroke", "velocity", "pressure", "saturation",
                                           "rms_error", "sensor", "deadline", "operator", "io",
                                           "shutdown"},
                                          ""))},
       {"abort_detail", nullable({{"type", "string"}})},
       {"abort_time_s", nullable(num(""))},
       {"error", nullable({{"type", "string"}})},
       {"table_name",
        {{"type", "string"}, {"description", "the shake table (server) that made it"}}},
       {"signals_deleted_at",
        nullable({{"type", "string"},
                  {"format", "date-time"},
                  {"description", "when retention deleted the signals (metrics remain)"}})},
       {"parent_run_id",
        nullable({{"type", "integer"}, {"description", "a pre-run's full-level run"}})}},
      {"id", "status", "spec_id"}, false);
  s["Signals"] =
      object({{"dt_s", num("control period x decimate")},
              {"decimate", {{"type", "integer"}}},
              {"samples", {{"type", "integer"}}},
              {"names", {{"type", "array"}, {"items", {{"type", "string"}}}}},
              {"signals", {{"type", "object"}, {"additionalProperties", num_array("")}}}},
             {"dt_s", "names", "signals"}, false);

  // ---- table
  s["LoopFigures"] = {{"type", "object"},
                      {"description",
                       "cycle compute time and wake-up lateness percentiles (us), "
                       "overruns, longest overrun burst; with a hardware plant, io: the I/O "
                       "link's cycles, fresh, missed, late, lost, duplicate, corrupt and "
                       "rejected frames and its round trip rtt_us (docs/io-protocol.md)"}};
  s["Table"] =
      object({{"state", str_enum({"idle", "identifying", "running", "fault"}, "")},
              {"plant", str_enum({"simulated", "udp"}, "")},
              {"pace", str_enum({"fast", "realtime"}, "")},
              {"table_name", {{"type", "string"}, {"description", "this server's table"}}},
              {"current_job", nullable(object({{"type", str_enum({"identification", "run"}, "")},
                                               {"id", {{"type", "integer"}}},
                                               {"progress", num("")},
                                               {"elapsed_s", num("")}},
                                              {}, false))},
              {"approved_identification_id", nullable({{"type", "integer"}})},
              {"fault", nullable(object({{"reason", {{"type", "string"}}},
                                         {"detail", {{"type", "string"}}},
                                         {"at", {{"type", "string"}}}},
                                        {}, false))},
              {"loop", nullable(ref("LoopFigures"))}},
             {"state", "plant", "pace"}, false);
  s["Health"] = object({{"status", str_enum({"ok"}, "")},
                        {"version", {{"type", "string"}}},
                        {"plant", str_enum({"simulated", "udp"}, "")}},
                       {"status"}, false);
  auto list_of = [](const char* item) {
    return object({{"items", {{"type", "array"}, {"items", ref(item)}}},
                   {"total", {{"type", "integer"}}},
                   {"limit", {{"type", "integer"}}},
                   {"offset", {{"type", "integer"}}}},
                  {"items", "total"}, false);
  };
  s["FleetTable"] =
      object({{"name", {{"type", "string"}}},
              {"this_server", {{"type", "boolean"}, {"description", "the table this server runs"}}},
              {"specs", {{"type", "integer"}}},
              {"identifications", {{"type", "integer"}}},
              {"runs", {{"type", "integer"}}},
              {"last_activity_at",
               nullable({{"type", "string"},
                         {"format", "date-time"},
                         {"description", "newest created_at of the table's records"}})}},
             {"name", "this_server", "specs", "identifications", "runs"}, false);
  s["FleetTables"] = object({{"this_table", {{"type", "string"}}},
                             {"items", {{"type", "array"}, {"items", ref("FleetTable")}}}},
                            {"this_table", "items"}, false);
  s["SpecList"] = list_of("SpecResource");
  s["IdentificationList"] = list_of("Identification");
  s["RunList"] = list_of("Run");
  s["Token"] = object({{"id", {{"type", "integer"}}},
                       {"name", {{"type", "string"}}},
                       {"role", str_enum({"viewer", "operator", "engineer"}, "")},
                       {"created_at", {{"type", "string"}, {"format", "date-time"}}},
                       {"last_used_at", nullable({{"type", "string"}, {"format", "date-time"}})},
                       {"revoked_at", nullable({{"type", "string"}, {"format", "date-time"}})},
                       {"active", {{"type", "boolean"}}}},
                      {"id", "name", "role", "created_at", "active"}, false);
  s["TokenList"] = list_of("Token");
  return s;
}

// ---- operations
struct Op {
  std::string method;  // lower case
  std::string path;
  std::string summary;
  std::string role;     // "" = no auth
  json request_schema;  // null = no body
  bool body_optional = false;
  std::vector<std::pair<int, json>> ok;  // status -> response object
  std::vector<int> errors;
  json parameters = json::array();
};

json problem_response(int status) {
  static const std::map<int, std::string> kText = {
      {400, "malformed JSON or bad request"},
      {401, "missing or invalid bearer token"},
      {403, "the token's role is insufficient"},
      {404, "no such resource"},
      {405, "method not allowed (Allow header)"},
      {409, "conflict with the table or resource state"},
      {413, "request body above the configured limit"},
      {415, "content type is not application/json"},
      {422, "well-formed but invalid; errors[] names the fields"},
      {500, "internal error"}};
  return {{"description", kText.at(status)},
          {"content", {{"application/problem+json", {{"schema", ref("Problem")}}}}}};
}

json json_response(const std::string& description, json schema) {
  return {{"description", description},
          {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}

json id_param() {
  return {{"name", "id"},
          {"in", "path"},
          {"required", true},
          {"schema", {{"type", "integer"}, {"minimum", 1}}}};
}
json query_param(const std::string& name, json schema, const std::string& description) {
  return {{"name", name},
          {"in", "query"},
          {"required", false},
          {"schema", std::move(schema)},
          {"description", description}};
}
json paging_params() {
  return json::array(
      {query_param("limit",
                   {{"type", "integer"}, {"minimum", 1}, {"maximum", 500}, {"default", 50}},
                   "page size"),
       query_param("offset", {{"type", "integer"}, {"minimum", 0}, {"default", 0}}, "")});
}

json table_param() {
  return query_param("table", {{"type", "string"}, {"example", "*"}},
                     "a shared archive's table: its name, or * for all (default: this server's)");
}

json netcdf_response(const std::string& description) {
  return {{"description", description},
          {"content",
           {{"application/x-netcdf", {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}};
}

std::vector<Op> operations() {
  const std::vector<int> read_errs = {401, 403, 404, 500};
  const std::vector<int> write_errs = {400, 401, 403, 409, 413, 415, 422, 500};
  std::vector<Op> ops;
  ops.push_back({"get",
                 "/api/v1/health",
                 "liveness",
                 "",
                 nullptr,
                 false,
                 {{200, json_response("ok", ref("Health"))}},
                 {500}});
  ops.push_back({"get",
                 "/api/v1/openapi.json",
                 "this document",
                 "",
                 nullptr,
                 false,
                 {{200, json_response("OpenAPI 3.0.3", {{"type", "object"}})}},
                 {}});
  ops.push_back({"get",
                 "/metrics",
                 "Prometheus text: requests by route and status, jobs by state, loop figures "
                 "(viewer token)",
                 "viewer",
                 nullptr,
                 false,
                 {{200,
                   {{"description", "text/plain; version=0.0.4"},
                    {"content", {{"text/plain", {{"schema", {{"type", "string"}}}}}}}}}},
                 {401, 403}});
  ops.push_back(
      {"get",
       "/api/v1/whoami",
       "the caller's token name and role (the web monitor shows Approve to engineers)",
       "viewer",
       nullptr,
       false,
       {{200,
         json_response(
             "caller",
             {{"type", "object"},
              {"required", {"name", "role"}},
              {"properties",
               {{"name", {{"type", "string"}}},
                {"role", {{"type", "string"}, {"enum", {"viewer", "operator", "engineer"}}}}}}})}},
       {401, 500}});
  ops.push_back({"get",
                 "/api/v1/table",
                 "state of the table",
                 "viewer",
                 nullptr,
                 false,
                 {{200, json_response("table", ref("Table"))}},
                 {401, 403, 500}});
  ops.push_back({"post",
                 "/api/v1/table/reset",
                 "clear a fault",
                 "operator",
                 nullptr,
                 false,
                 {{200, json_response("table", ref("Table"))}},
                 {401, 403, 409, 500}});
  ops.push_back({"post",
                 "/api/v1/specs",
                 "create a test specification (immutable)",
                 "operator",
                 ref("Spec"),
                 false,
                 {{201, json_response("created", ref("SpecResource"))}},
                 {400, 401, 403, 413, 415, 422, 500}});
  Op list_specs{
      "get",   "/api/v1/specs", "list specifications (without bulky samples)",   "viewer",
      nullptr, false,           {{200, json_response("page", ref("SpecList"))}}, {401, 403, 422}};
  list_specs.parameters = paging_params();
  list_specs.parameters.push_back(table_param());
  ops.push_back(list_specs);
  Op get_spec{"get",
              "/api/v1/specs/{id}",
              "one specification",
              "viewer",
              nullptr,
              false,
              {{200, json_response("spec", ref("SpecResource"))}},
              read_errs};
  get_spec.parameters = json::array({id_param()});
  ops.push_back(get_spec);
  Op predict{"get",
             "/api/v1/specs/{id}/prediction",
             "feasibility prediction: peaks against limits with margins, tracking error",
             "viewer",
             nullptr,
             false,
             {{200, json_response("prediction", {{"type", "object"}})}},
             {401, 403, 404, 409, 422, 500}};
  predict.parameters =
      json::array({id_param(),
                   query_param("identification_id", {{"type", "integer"}, {"minimum", 1}},
                               "default: the approved one"),
                   query_param("level_db", {{"type", "number"}, {"minimum", -40}, {"maximum", 12}},
                               "default: the spec's")});
  ops.push_back(predict);
  Op del_spec{"delete",
              "/api/v1/specs/{id}",
              "delete a specification no run uses",
              "operator",
              nullptr,
              false,
              {{204, {{"description", "deleted"}}}},
              {401, 403, 404, 409, 500}};
  del_spec.parameters = json::array({id_param()});
  ops.push_back(del_spec);
  ops.push_back({"post",
                 "/api/v1/identifications",
                 "start an identification",
                 "operator",
                 ref("IdentificationRequest"),
                 true,
                 {{202, json_response("queued", ref("Identification"))}},
                 write_errs});
  Op list_ident{"get",
                "/api/v1/identifications",
                "list identifications",
                "viewer",
                nullptr,
                false,
                {{200, json_response("page", ref("IdentificationList"))}},
                {401, 403, 422}};
  list_ident.parameters = paging_params();
  list_ident.parameters.push_back(table_param());
  ops.push_back(list_ident);
  Op get_ident{"get",
               "/api/v1/identifications/{id}",
               "one identification",
               "viewer",
               nullptr,
               false,
               {{200, json_response("identification", ref("Identification"))}},
               read_errs};
  get_ident.parameters = json::array({id_param()});
  ops.push_back(get_ident);
  Op frf{"get",
         "/api/v1/identifications/{id}/frf",
         "AF, FRF, IF, coherence (409 unless completed)",
         "viewer",
         nullptr,
         false,
         {{200, json_response("spectra", ref("Frf"))}},
         {401, 403, 404, 409, 422}};
  frf.parameters = json::array(
      {id_param(), query_param("decimate", {{"type", "integer"}, {"minimum", 1}, {"default", 1}},
                               "every N-th bin")});
  ops.push_back(frf);
  Op approve{"post",
             "/api/v1/identifications/{id}/approve",
             "approve a completed identification (supersedes the previous one)",
             "engineer",
             nullptr,
             false,
             {{200, json_response("approved", ref("Identification"))}},
             {401, 403, 404, 409, 500}};
  approve.parameters = json::array({id_param()});
  ops.push_back(approve);
  Op abort_ident{"post",
                 "/api/v1/identifications/{id}/abort",
                 "abort a queued or running identification (planned stop; it ends failed with "
                 "error \"aborted by operator ...\", nothing of it is kept)",
                 "operator",
                 nullptr,
                 false,
                 {{202, json_response("aborting", ref("Identification"))}},
                 {401, 403, 404, 409, 500}};
  abort_ident.parameters = json::array({id_param()});
  ops.push_back(abort_ident);
  ops.push_back({"post",
                 "/api/v1/runs",
                 "run a specification (409: table busy or in fault, no approved identification, "
                 "identification not completed, simulation on hardware; 404 unknown spec)",
                 "operator",
                 ref("RunRequest"),
                 false,
                 {{202, json_response("queued", ref("Run"))}},
                 {400, 401, 403, 404, 409, 413, 415, 422, 500}});
  Op list_runs{"get",
               "/api/v1/runs",
               "list runs",
               "viewer",
               nullptr,
               false,
               {{200, json_response("page", ref("RunList"))}},
               {401, 403, 422}};
  list_runs.parameters = paging_params();
  list_runs.parameters.push_back(table_param());
  list_runs.parameters.push_back(
      query_param("spec_id", {{"type", "integer"}, {"minimum", 1}}, "only runs of this spec"));
  ops.push_back(list_runs);
  Op get_run{"get",
             "/api/v1/runs/{id}",
             "one run",
             "viewer",
             nullptr,
             false,
             {{200, json_response("run", ref("Run"))}},
             read_errs};
  get_run.parameters = json::array({id_param()});
  ops.push_back(get_run);
  Op signals{"get",
             "/api/v1/runs/{id}/signals",
             "archived time histories (409 until finished)",
             "viewer",
             nullptr,
             false,
             {{200,
               {{"description", "signals"},
                {"content",
                 {{"application/json", {{"schema", ref("Signals")}}},
                  {"text/csv",
                   {{"schema", {{"type", "string"}, {"description", "header t_s,<names>"}}}}}}}}}},
             {401, 403, 404, 409, 422}};
  signals.parameters = json::array(
      {id_param(),
       query_param("names", {{"type", "string"}, {"example", "aref,a,err,x,dp,ysp,u"}},
                   "comma-separated: t, aref, a, err, x, dp, ysp, u; default all"),
       query_param("decimate",
                   {{"type", "integer"}, {"minimum", 1}, {"maximum", 1000000}, {"default", 1}},
                   "every N-th sample"),
       query_param("format", {{"type", "string"}, {"enum", {"json", "csv"}}, {"default", "json"}},
                   "")});
  ops.push_back(signals);
  Op abort_run{"post",
               "/api/v1/runs/{id}/abort",
               "abort (fades the drive out)",
               "operator",
               nullptr,
               false,
               {{202, json_response("aborting", ref("Run"))}},
               {401, 403, 404, 409, 500}};
  abort_run.parameters = json::array({id_param()});
  ops.push_back(abort_run);
  ops.push_back({"get",
                 "/api/v1/tables",
                 "the shake tables of this archive (a fleet shares one), by name, with their "
                 "record counts; this server's own table is always listed",
                 "viewer",
                 nullptr,
                 false,
                 {{200, json_response("tables", ref("FleetTables"))}},
                 {401, 403, 500}});
  Op del_run{"delete",
             "/api/v1/runs/{id}",
             "retention: delete a finished run's signals; the run, its metrics and an audit entry "
             "saying what was freed stay (409 while it runs, or for another table's run)",
             "engineer",
             nullptr,
             false,
             {{204, {{"description", "signals deleted (or already gone)"}}}},
             {401, 403, 404, 409, 500}};
  del_run.parameters = json::array({id_param()});
  ops.push_back(del_run);
  const json format_param =
      query_param("format", {{"type", "string"}, {"enum", {"netcdf"}}, {"default", "netcdf"}}, "");
  Op export_run{"get",
                "/api/v1/runs/{id}/export",
                "the run as a netCDF-4 file: signals on time with units, the test conditions as "
                "attributes (409 until finished)",
                "viewer",
                nullptr,
                false,
                {{200, netcdf_response("netCDF-4 (HDF5) file")}},
                {401, 403, 404, 409, 422}};
  export_run.parameters = json::array({id_param(), format_param});
  ops.push_back(export_run);
  Op export_ident{"get",
                  "/api/v1/identifications/{id}/export",
                  "the identification as a netCDF-4 file: spectra on frequency (complex ones as "
                  "NAME_real, NAME_imag), the identified parameters as attributes",
                  "viewer",
                  nullptr,
                  false,
                  {{200, netcdf_response("netCDF-4 (HDF5) file")}},
                  {401, 403, 404, 422}};
  export_ident.parameters = json::array({id_param(), format_param});
  ops.push_back(export_ident);
  Op ws{"get",
        "/api/v1/telemetry",
        "WebSocket upgrade. Server messages: hello, frame (25/s, samples aref,a,err,x,dp,ysp,u at "
        "rate_hz, dropped count), state, event. Client may send {\"rate_hz\": R}. Token as "
        "Authorization header or ?token=; Origin checked against the allow-list.",
        "viewer",
        nullptr,
        false,
        {{101, {{"description", "switching protocols"}}}},
        {400, 401, 403}};
  ws.parameters =
      json::array({query_param("rate_hz",
                               {{"type", "number"},
                                {"minimum", 0},
                                {"exclusiveMinimum", true},
                                {"maximum", 1000},
                                {"default", 1000}},
                               "decimated sample rate"),
                   query_param("token", {{"type", "string"}}, "bearer token for browsers")});
  ops.push_back(ws);
  Op list_tokens{"get",
                 "/api/v1/tokens",
                 "API tokens: names, roles, created and last-used times, never their values",
                 "engineer",
                 nullptr,
                 false,
                 {{200, json_response("page", ref("TokenList"))}},
                 {401, 403, 422}};
  list_tokens.parameters = paging_params();
  ops.push_back(list_tokens);
  Op get_token{"get",
               "/api/v1/tokens/{id}",
               "one API token",
               "engineer",
               nullptr,
               false,
               {{200, json_response("token", ref("Token"))}},
               {401, 403, 404}};
  get_token.parameters = json::array({id_param()});
  ops.push_back(get_token);
  Op revoke_token{"delete",
                  "/api/v1/tokens/{id}",
                  "revoke a token at once; 409 when already revoked or the last active "
                  "engineer token",
                  "engineer",
                  nullptr,
                  false,
                  {{200, json_response("revoked", ref("Token"))}},
                  {401, 403, 404, 409}};
  revoke_token.parameters = json::array({id_param()});
  ops.push_back(revoke_token);
  return ops;
}

json build() {
  json doc;
  doc["openapi"] = "3.0.3";
  doc["info"] = {{"title", "ShakeLab API"},
                 {"version", "0.1.0"},
                 {"description",
                  "Servo-hydraulic shake table service (Ramirez Senent et al., Vibration 2020). "
                  "SI units, units in field names. Roles: viewer < operator < engineer; each "
                  "operation's minimum role is in x-min-role. Errors are RFC 7807 "
                  "application/problem+json."}};
  doc["servers"] = json::array({{{"url", "/"}}});
  doc["components"]["schemas"] = schemas();
  doc["components"]["securitySchemes"]["bearerAuth"] = {
      {"type", "http"}, {"scheme", "bearer"}, {"description", "random token, stored hashed"}};
  doc["security"] = json::array({{{"bearerAuth", json::array()}}});
  json paths = json::object();
  for (const auto& op : operations()) {
    json o;
    o["summary"] = op.summary;
    o["operationId"] = op.method + op.path;
    std::replace_if(
        o["operationId"].get_ref<std::string&>().begin(),
        o["operationId"].get_ref<std::string&>().end(),
        [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
    if (op.role.empty()) {
      o["security"] = json::array();
    } else {
      o["x-min-role"] = op.role;
    }
    if (!op.parameters.empty()) o["parameters"] = op.parameters;
    if (!op.request_schema.is_null()) {
      o["requestBody"] = {{"required", !op.body_optional},
                          {"content", {{"application/json", {{"schema", op.request_schema}}}}}};
    }
    json responses = json::object();
    for (const auto& [status, r] : op.ok) responses[std::to_string(status)] = r;
    for (int status : op.errors) responses[std::to_string(status)] = problem_response(status);
    o["responses"] = std::move(responses);
    paths[op.path][op.method] = std::move(o);
  }
  doc["paths"] = std::move(paths);
  return doc;
}

}  // namespace

const json& openapi_document() {
  static const json kDoc = build();
  return kDoc;
}

std::vector<std::pair<std::string, std::string>> documented_routes() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [path, item] : openapi_document()["paths"].items()) {
    for (const auto& [method, _] : item.items()) {
      std::string m = method;
      std::transform(m.begin(), m.end(), m.begin(),
                     [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
      out.emplace_back(m, path);
    }
  }
  return out;
}

}  // namespace shakelab::api

#include "api/run_outcome.hpp"

#include <cmath>

#include "api/mapping.hpp"

namespace shakelab::api {
using nlohmann::json;

namespace {
// A lost sensor leaves a measured peak NaN: JSON has no NaN, null says "not known".
json finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json finite(const std::optional<double>& v) { return v ? finite(*v) : json(nullptr); }
json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
}  // namespace

json to_json(const jobs::RunMetrics& m) {
  json bands = json::array();
  for (const auto& b : m.bands)
    bands.push_back({{"band_hz", {b.lo_hz, b.hi_hz}}, {"rms_m_s2", b.rms_m_s2}});
  return {{"accel_error_rms_m_s2", m.accel_error_rms_m_s2},
          {"accel_error_peak_m_s2", m.accel_error_peak_m_s2},
          {"accel_error_rms_rel", m.accel_error_rms_rel},
          {"accel_error_rms_true_m_s2", opt(m.accel_error_rms_true_m_s2)},
          {"peak_displacement_m", m.peak_displacement_m},
          {"peak_velocity_m_s", m.peak_velocity_m_s},
          {"peak_accel_m_s2", m.peak_accel_m_s2},
          {"reference_peak_accel_m_s2", m.reference_peak_accel_m_s2},
          {"duration_s", m.duration_s},
          {"band_rms_error_m_s2", std::move(bands)},
          {"accel_error_rms_given_m_s2", m.accel_error_rms_given_m_s2},
          {"accel_error_rms_given_true_m_s2", opt(m.accel_error_rms_given_true_m_s2)},
          {"accel_error_rms_conditioned_m_s2", opt(m.accel_error_rms_conditioned_m_s2)},
          {"reference_difference_rms_m_s2", m.reference_difference_rms_m_s2},
          {"reference_as_given", m.reference_as_given},
          {"reference_reason", m.reference_reason},
          {"record", to_json(m.record)},
          {"stop", m.stop ? to_json(*m.stop) : json(nullptr)},
          {"acceptance_passed", nullptr}};  // the verdict's (add_outcome)
}

json to_json(const jobs::RecordMetrics& r) {
  return {{"duration_s", r.duration_s},
          {"peak_accel_m_s2", finite(r.peak_accel_m_s2)},
          {"peak_accel_true_m_s2", finite(r.peak_accel_true_m_s2)},
          {"peak_displacement_m", finite(r.peak_displacement_m)},
          {"peak_velocity_m_s", finite(r.peak_velocity_m_s)},
          {"valve_saturated_s", r.valve_saturated_s}};
}

json to_json(const jobs::StopMetrics& s) {
  return {{"reason", rt::to_string(s.trip.reason)},
          {"detail", trip_detail(s.trip)},
          {"started_s", s.started_s},
          {"duration_s", s.duration_s},
          {"peak_accel_m_s2", finite(s.peak_accel_m_s2)},
          {"peak_accel_true_m_s2", finite(s.peak_accel_true_m_s2)},
          {"peak_stop_accel_m_s2", finite(s.peak_stop_accel_m_s2)},
          {"peak_stop_accel_true_m_s2", finite(s.peak_stop_accel_true_m_s2)},
          {"peak_velocity_m_s", finite(s.peak_velocity_m_s)},
          {"final_displacement_m", finite(s.final_displacement_m)},
          {"valve_saturated_s", s.valve_saturated_s},
          {"planned_decel_m_s2", s.planned_decel_m_s2},
          {"fit", rt::to_string(s.fit)},
          {"mode", rt::to_string(s.mode)},
          {"above_limit", s.above_limit},
          {"settled", s.settled}};
}

json to_json(const jobs::Verdict& v) {
  return {{"passed", v.passed ? json(*v.passed) : json(nullptr)}, {"reasons", v.reasons}};
}

jobs::Criteria criteria_of(const SpecDocument& spec) {
  const auto& a = spec.acceptance;
  return {a.accel_error_rms_m_s2, a.response_spectrum, a.psd};
}

void add_outcome(json& metrics, const jobs::Verdict& v) {
  if (const auto& r = v.response_spectrum) {
    metrics["response_spectrum"] = {{"freq_hz", r->freq_hz},     {"required", r->required},
                                    {"achieved", r->achieved},   {"ratio_min", r->ratio_min},
                                    {"ratio_max", r->ratio_max}, {"passed", r->passed}};
  } else if (v.response_spectrum_error) {
    metrics["response_spectrum"] = {{"passed", false}, {"error", *v.response_spectrum_error}};
  }
  if (const auto& p = v.psd) {
    metrics["psd"] = {
        {"freq_hz", p->freq_hz},   {"reference", p->reference},         {"measured", p->measured},
        {"worst_db", p->worst_db}, {"worst_freq_hz", p->worst_freq_hz}, {"passed", p->passed}};
  } else if (v.psd_error) {
    metrics["psd"] = {{"passed", false}, {"error", *v.psd_error}};
  }
  metrics["acceptance"] = to_json(v);
  metrics["acceptance_passed"] = v.passed ? json(*v.passed) : json(nullptr);
}

void never_passes(json& metrics, const std::string& why) {
  metrics["acceptance_passed"] = false;
  json& a = metrics["acceptance"];
  if (!a.is_object() || !a.contains("reasons") || a["reasons"].empty())
    a = {{"passed", false}, {"reasons", json::array({why})}};
  a["passed"] = false;
}

}  // namespace shakelab::api

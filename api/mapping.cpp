#include "api/mapping.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "api/enum_json.hpp"
#include "api/identification_request.hpp"
#include "api/json_body.hpp"
#include "api/problem.hpp"
#include "api/spec.hpp"
#include "engine/enum_tables.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

/// Full spool stroke of the paper's valve (10 V * 1.8e-4 m/V): Table 2 normalises by it.
constexpr double kFullSpoolStroke_m = 1.8e-3;

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

const std::vector<double>* lookup(const SignalSet& set, const std::string& name) {
  for (const auto& [n, v] : set.signals) {
    if (n == name) return &v;
  }
  return nullptr;
}

std::size_t checked_length(const SignalSet& set, const std::vector<std::string>& names,
                           int decimate) {
  if (decimate < 1) {
    throw std::invalid_argument("decimate = " + std::to_string(decimate) + " must be >= 1");
  }
  std::optional<std::size_t> n;
  for (const auto& [name, v] : set.signals) {
    if (n && *n != v.size()) {
      throw std::invalid_argument("signal '" + name + "' has " + std::to_string(v.size()) +
                                  " samples, others " + std::to_string(*n));
    }
    n = v.size();
  }
  for (const auto& name : names) {
    if (name != "t" && lookup(set, name) == nullptr) {
      throw std::invalid_argument("signal '" + name + "' is not in the set");
    }
  }
  return n.value_or(0);
}

json complex_json(const std::vector<std::complex<double>>& v, int decimate) {
  json re = json::array();
  json im = json::array();
  for (std::size_t i = 0; i < v.size(); i += static_cast<std::size_t>(decimate)) {
    re.push_back(v[i].real());
    im.push_back(v[i].imag());
  }
  return {{"re", std::move(re)}, {"im", std::move(im)}};
}

json job_json(const JobRef& j) { return {{"type", rt::to_string(j.kind)}, {"id", j.id}}; }

}  // namespace

std::string trip_detail(const rt::Trip& t) {
  std::ostringstream d;
  d << rt::to_string(t.reason);
  if (t.channel != rt::SensorChannel::kNone) d << " (" << rt::to_string(t.channel) << ")";
  if (t.reason != rt::TripReason::kOperator) d << ": value " << t.value << ", limit " << t.limit;
  return d.str();
}

json to_json(const std::optional<JobRef>& job) { return job ? job_json(*job) : json(nullptr); }

json health_to_json(std::string_view version, std::string_view plant) {
  return {{"status", "ok"}, {"version", version}, {"plant", plant}};
}

json list_to_json(json items, std::int64_t total, const Pagination& page) {
  return {{"items", std::move(items)},
          {"total", total},
          {"limit", page.limit},
          {"offset", page.offset}};
}

json to_json(const rt::LoopStatsSnapshot& l) {
  auto us = [](const rt::LatencySummary& q) {
    return json{{"p50", q.p50_s * 1e6},
                {"p99", q.p99_s * 1e6},
                {"p999", q.p999_s * 1e6},
                {"max", q.max_s * 1e6}};
  };
  return {{"cycles", l.cycles},          {"paced_cycles", l.paced_cycles},
          {"compute_us", us(l.compute)}, {"lateness_us", us(l.lateness)},
          {"overruns", l.overruns},      {"longest_overrun_burst", l.longest_overrun_burst}};
}

json to_json(const TableView& t) {
  json j = {{"state", t.state}, {"plant", t.plant}, {"pace", rt::to_string(t.pace)}};
  if (t.current_job) {
    j["current_job"] = {{"type", rt::to_string(t.current_job->job.kind)},
                        {"id", t.current_job->job.id},
                        {"progress", t.current_job->progress},
                        {"elapsed_s", t.current_job->elapsed_s}};
  } else {
    j["current_job"] = nullptr;
  }
  j["approved_identification_id"] = opt(t.approved_identification_id);
  j["fault"] =
      t.fault ? json{{"reason", t.fault->reason}, {"detail", t.fault->detail}, {"at", t.fault->at}}
              : json(nullptr);
  j["loop"] = t.loop ? to_json(*t.loop) : json(nullptr);
  return j;
}

json to_json(const sysid::HydraulicEstimate& h) {
  return {{"area_m2", h.area_m2},
          {"bulk_modulus_pa", h.bulk_modulus_pa},
          {"flow_gain_m2_s_pa05", h.flow_gain},
          {"flow_gain_normalised", h.flow_gain * kFullSpoolStroke_m},
          {"rod_damping_ns_m", h.rod_damping_ns_m},
          {"rod_mass_kg", h.rod_mass_kg},
          {"spool_gain_m_v", h.spool_gain_m_v},
          {"spool_time_constant_s", h.spool_time_constant_s}};
}

json quality_details_json(const sysid::IdentificationQuality& q) {
  json bands = json::array();
  for (const auto& b : q.bands) {
    bands.push_back({{"band_hz", {b.lo_hz, b.hi_hz}},
                     {"force_snr_db", b.force_snr_db},
                     {"accel_snr_db", b.accel_snr_db},
                     {"h1_bias", b.h1_bias},
                     {"mean_coherence", b.mean_coherence},
                     {"excitation_rms_v", b.excitation_rms_v}});
  }
  const auto& n = q.noise_floor;
  json noise = nullptr;
  if (n.measured) {
    noise = {{"duration_s", n.duration_s},
             {"accel_rms_m_s2", n.accel_rms_m_s2},
             {"displacement_rms_m", n.displacement_rms_m},
             {"p1_rms_pa", n.p1_rms_pa},
             {"p2_rms_pa", n.p2_rms_pa},
             {"spool_rms_m", n.spool_rms_m},
             {"force_rms_n", n.force_rms_n}};
  }
  return {{"estimator", to_string(q.estimator_used)},
          {"estimator_reason", q.estimator_reason},
          {"hv_kappa", q.hv_kappa},
          {"noise_floor", std::move(noise)},
          {"bands", std::move(bands)},
          {"excitation",
           {{"kind", to_string(q.excitation)},
            {"peak_v", q.excitation_peak_v},
            {"rms_v", q.excitation_rms_v}}}};
}

void quality_details_from_json(const json& j, sysid::IdentificationQuality& q) {
  if (!j.is_object()) return;
  q.estimator_used = archived_enum(j, "estimator", sysid::Estimator::kH1);
  q.estimator_reason = j.value("estimator_reason", std::string());
  q.hv_kappa = j.value("hv_kappa", 0.0);
  if (j.contains("noise_floor") && j["noise_floor"].is_object()) {
    const auto& n = j["noise_floor"];
    auto& f = q.noise_floor;
    f.measured = true;
    f.duration_s = n.value("duration_s", 0.0);
    f.accel_rms_m_s2 = n.value("accel_rms_m_s2", 0.0);
    f.displacement_rms_m = n.value("displacement_rms_m", 0.0);
    f.p1_rms_pa = n.value("p1_rms_pa", 0.0);
    f.p2_rms_pa = n.value("p2_rms_pa", 0.0);
    f.spool_rms_m = n.value("spool_rms_m", 0.0);
    f.force_rms_n = n.value("force_rms_n", 0.0);
  }
  q.bands.clear();
  if (j.contains("bands") && j["bands"].is_array()) {
    for (const auto& b : j["bands"]) {
      sysid::BandQuality bq;
      if (b.contains("band_hz") && b["band_hz"].is_array() && b["band_hz"].size() == 2) {
        bq.lo_hz = b["band_hz"][0].get<double>();
        bq.hi_hz = b["band_hz"][1].get<double>();
      }
      bq.force_snr_db = b.value("force_snr_db", 0.0);
      bq.accel_snr_db = b.value("accel_snr_db", 0.0);
      bq.h1_bias = b.value("h1_bias", 0.0);
      bq.mean_coherence = b.value("mean_coherence", 0.0);
      bq.excitation_rms_v = b.value("excitation_rms_v", 0.0);
      q.bands.push_back(bq);
    }
  }
  if (j.contains("excitation") && j["excitation"].is_object()) {
    const auto& e = j["excitation"];
    q.excitation = archived_enum(e, "kind", sysid::ExcitationKind::kFlat);
    q.excitation_peak_v = e.value("peak_v", 0.0);
    q.excitation_rms_v = e.value("rms_v", 0.0);
  }
}

json identification_quality_json(const sysid::IdentificationQuality& q,
                                 const sysid::HydraulicEstimate* h) {
  json quality = {{"min_coherence_in_band", q.min_coherence_in_band},
                  {"mean_coherence_in_band", q.mean_coherence_in_band},
                  {"low_coherence_bins", q.low_coherence_bins},
                  {"band_hz", {q.band_lo_hz, q.band_hi_hz}},
                  {"condition_number", h ? json(h->condition_number) : json()},
                  {"fit_residual_rel", h ? json(h->fit_residual_rel) : json()}};
  quality.update(quality_details_json(q));
  return quality;
}

json frf_to_json(const sysid::FrequencyResponse& f, const sysid::FrequencyResponse& voltage,
                 int decimate) {
  if (decimate < 1) {
    throw std::invalid_argument("decimate = " + std::to_string(decimate) + " must be >= 1");
  }
  const auto step = static_cast<std::size_t>(decimate);
  json freq = json::array();
  for (std::size_t i = 0; i < f.freq_hz.size(); i += step) freq.push_back(f.freq_hz[i]);
  json coh = json::array();
  for (std::size_t i = 0; i < f.coherence.size(); i += step) coh.push_back(f.coherence[i]);
  json j = {{"freq_hz", std::move(freq)},          {"decimate", decimate},
            {"af", complex_json(f.af, decimate)},  {"frf", complex_json(f.frf, decimate)},
            {"if", complex_json(f.inv, decimate)}, {"coherence", std::move(coh)}};
  if (voltage.freq_hz.empty()) {
    j["voltage_frf"] = nullptr;
  } else {
    j["voltage_frf"] = complex_json(voltage.af, decimate);
    j["voltage_freq_hz"] = json::array();
    for (std::size_t i = 0; i < voltage.freq_hz.size(); i += step) {
      j["voltage_freq_hz"].push_back(voltage.freq_hz[i]);
    }
  }
  j["units"] = {{"freq_hz", "Hz"},       {"af", "(m/s^2)/N"},          {"frf", "(m/s^2)/(N/s)"},
                {"if", "(N/s)/(m/s^2)"}, {"voltage_frf", "(m/s^2)/V"}, {"complex", "re/im"}};
  return j;
}

json signals_to_json(const SignalSet& set, const std::vector<std::string>& names, int decimate) {
  const std::size_t n = checked_length(set, names, decimate);
  const auto step = static_cast<std::size_t>(decimate);
  json sig = json::object();
  for (const auto& name : names) {
    json arr = json::array();
    if (name == "t") {
      for (std::size_t i = 0; i < n; i += step) arr.push_back(set.dt_s * static_cast<double>(i));
    } else {
      const auto& v = *lookup(set, name);
      for (std::size_t i = 0; i < n; i += step) arr.push_back(v[i]);
    }
    sig[name] = std::move(arr);
  }
  return {{"dt_s", set.dt_s * decimate},
          {"decimate", decimate},
          {"samples", n == 0 ? 0 : (n - 1) / step + 1},
          {"names", names},
          {"signals", std::move(sig)}};
}

std::string signals_to_csv(const SignalSet& set, const std::vector<std::string>& names,
                           int decimate) {
  const std::size_t n = checked_length(set, names, decimate);
  std::vector<const std::vector<double>*> cols;
  std::vector<std::string> kept;
  std::string out = "t_s";
  for (const auto& name : names) {
    if (name == "t") continue;  // the time column is always first
    cols.push_back(lookup(set, name));
    out += "," + name;
  }
  out += '\n';
  char buf[32];
  for (std::size_t i = 0; i < n; i += static_cast<std::size_t>(decimate)) {
    std::snprintf(buf, sizeof buf, "%.17g", set.dt_s * static_cast<double>(i));
    out += buf;
    for (const auto* c : cols) {
      std::snprintf(buf, sizeof buf, ",%.17g", (*c)[i]);
      out += buf;
    }
    out += '\n';
  }
  return out;
}

json telemetry_hello(double rate_hz, double frame_rate_hz) {
  return {{"type", "hello"}, {"rate_hz", rate_hz}, {"frame_rate_hz", frame_rate_hz}};
}

json telemetry_state(std::string_view state, const std::optional<JobRef>& job) {
  return {{"type", "state"}, {"state", state}, {"job", to_json(job)}};
}

json telemetry_event(const TelemetryEventView& e) {
  return {{"type", "event"},         {"event", e.event},        {"job", to_json(e.job)},
          {"reason", opt(e.reason)}, {"detail", opt(e.detail)}, {"t_s", e.t_s}};
}

double parse_telemetry_client_message(std::string_view text, double max_rate_hz) {
  const json body = parse_body(text);
  if (!body.is_object()) throw validation("/", "expected a JSON object {\"rate_hz\": R}");
  reject_unknown_keys(body, "", {"rate_hz"});
  const double r = require<double>(body, "/rate_hz");
  if (!(r > 0.0) || r > max_rate_hz) {
    throw validation("/rate_hz", "/rate_hz = " + fmt_num(r) + " Hz must be in (0, " +
                                     fmt_num(max_rate_hz) + "]");
  }
  return r;
}

json telemetry_rate(double rate_hz) { return {{"type", "rate"}, {"rate_hz", rate_hz}}; }

json telemetry_error(const Problem& problem) {
  return {{"type", "error"}, {"problem", to_json(problem)}};
}

}  // namespace shakelab::api

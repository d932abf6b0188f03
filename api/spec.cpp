#include "api/spec.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "api/at2.hpp"
#include "api/enum_json.hpp"
#include "api/enum_tables.hpp"
#include "api/json_body.hpp"
#include "api/problem.hpp"

namespace shakelab::api {
namespace {

using control::ControllerKind;
using control::Variant;
using nlohmann::json;

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw validation(field, message);
}

double positive(const json& body, const std::string& p, const char* unit) {
  const double v = require<double>(body, p);
  if (!(v > 0.0)) fail(p, p + " = " + fmt_num(v) + " " + unit + " must be > 0");
  return v;
}

void check_duration(const std::string& p, double duration_s, const SpecLimits& limits) {
  if (!(duration_s > 0.0)) fail(p, p + " = " + fmt_num(duration_s) + " s must be > 0");
  if (duration_s > limits.max_duration_s) {
    fail(p, p + " = " + fmt_num(duration_s) + " s exceeds the longest allowed " +
                fmt_num(limits.max_duration_s) + " s");
  }
}

// A synthesised reference shorter than its fades, or than a few control periods, cannot be
// played: refused at its field here rather than by the engine when the reference is built.
void check_playable(const std::string& p, double duration_s, const SpecLimits& limits) {
  const double shortest = std::max(limits.min_played_duration_s,
                                   static_cast<double>(limits.min_record_samples) * limits.dt_s);
  if (duration_s < shortest) {
    fail(p, p + " = " + fmt_num(duration_s) + " s is shorter than the shortest playable " +
                fmt_num(shortest) + " s (the fade-in and fade-out together)");
  }
}

void check_record_step(const std::string& p, const std::string& name, double dt_s,
                       const SpecLimits& limits) {
  if (!(dt_s >= limits.min_record_dt_s && dt_s <= limits.max_record_dt_s)) {
    fail(p, name + " = " + fmt_num(dt_s) + " s: the sample period must be in [" +
                fmt_num(limits.min_record_dt_s) + ", " + fmt_num(limits.max_record_dt_s) + "] s");
  }
}

void check_record_length(const std::string& p, std::size_t n, const SpecLimits& limits) {
  if (n < limits.min_record_samples) {
    fail(p, p + " holds " + std::to_string(n) + " samples, at least " +
                std::to_string(limits.min_record_samples) + " are needed");
  }
}

void check_below_nyquist(const std::string& p, double f_hz, const SpecLimits& limits) {
  if (!(f_hz > 0.0)) fail(p, p + " = " + fmt_num(f_hz) + " Hz must be > 0");
  if (f_hz >= limits.nyquist_hz()) {
    fail(p, p + " = " + fmt_num(f_hz) + " Hz is not below the Nyquist frequency " +
                fmt_num(limits.nyquist_hz()) + " Hz");
  }
}

RandomReference parse_random(const json& body, const SpecLimits& limits) {
  const std::string r = "/reference";
  reject_unknown_keys(
      body, r,
      {"kind", "band_hz", "duration_s", "peak_accel_m_s2", "rms_accel_m_s2", "seed", "window"});
  RandomReference ref;
  const auto band = require<std::vector<double>>(body, r + "/band_hz");
  if (band.size() != 2) {
    fail(r + "/band_hz", r + "/band_hz: expected [low, high] in Hz, got " +
                             std::to_string(band.size()) + " numbers");
  }
  check_below_nyquist(r + "/band_hz/0", band[0], limits);
  check_below_nyquist(r + "/band_hz/1", band[1], limits);
  if (!(band[1] > band[0])) {
    fail(r + "/band_hz/1", r + "/band_hz = [" + fmt_num(band[0]) + ", " + fmt_num(band[1]) +
                               "] Hz: the band must be increasing");
  }
  ref.band_lo_hz = band[0];
  ref.band_hi_hz = band[1];
  ref.duration_s = require<double>(body, r + "/duration_s");
  check_duration(r + "/duration_s", ref.duration_s, limits);
  check_playable(r + "/duration_s", ref.duration_s, limits);
  const bool has_peak = !absent(body, r + "/peak_accel_m_s2");
  const bool has_rms = !absent(body, r + "/rms_accel_m_s2");
  if (has_peak == has_rms) {
    fail(r + (has_peak ? "/rms_accel_m_s2" : "/peak_accel_m_s2"),
         r + ": give exactly one of peak_accel_m_s2 and rms_accel_m_s2" +
             (has_peak ? " (both given)" : " (neither given)"));
  }
  if (has_peak) ref.peak_accel_m_s2 = positive(body, r + "/peak_accel_m_s2", "m/s^2");
  if (has_rms) ref.rms_accel_m_s2 = positive(body, r + "/rms_accel_m_s2", "m/s^2");
  ref.seed = value_or<std::uint64_t>(body, r + "/seed", 1);
  ref.window = enum_field(body, r + "/window", RandomWindow::kHann);
  return ref;
}

SineSweepReference parse_sweep(const json& body, const SpecLimits& limits) {
  const std::string r = "/reference";
  reject_unknown_keys(body, r, {"kind", "f0_hz", "f1_hz", "duration_s", "amplitude_m_s2", "sweep"});
  SineSweepReference ref;
  ref.f0_hz = require<double>(body, r + "/f0_hz");
  check_below_nyquist(r + "/f0_hz", ref.f0_hz, limits);
  ref.f1_hz = require<double>(body, r + "/f1_hz");
  check_below_nyquist(r + "/f1_hz", ref.f1_hz, limits);
  if (ref.f0_hz == ref.f1_hz) {
    fail(r + "/f1_hz", r + "/f1_hz = " + fmt_num(ref.f1_hz) + " Hz must differ from f0_hz");
  }
  ref.duration_s = require<double>(body, r + "/duration_s");
  check_duration(r + "/duration_s", ref.duration_s, limits);
  check_playable(r + "/duration_s", ref.duration_s, limits);
  ref.amplitude_m_s2 = positive(body, r + "/amplitude_m_s2", "m/s^2");
  ref.sweep = enum_field(body, r + "/sweep", SweepLaw::kLog);
  return ref;
}

RecordReference parse_record(const json& body, const SpecLimits& limits) {
  const std::string r = "/reference";
  RecordReference ref;
  if (absent(body, r + "/format") && !absent(body, r + "/text")) {
    fail(r + "/format", r + "/format is required (\"at2\") for a record given as text");
  }
  const RecordFormat format = enum_field(body, r + "/format", RecordFormat::kSamples);
  if (format == RecordFormat::kAt2) {
    reject_unknown_keys(body, r, {"kind", "format", "text", "scale", "conditioning"});
    ref.format = RecordFormat::kAt2;
    ref.at2_text = require<std::string>(body, r + "/text");
    try {
      At2Record at2 = parse_at2(ref.at2_text);
      ref.dt_s = at2.dt_s;
      ref.accel_m_s2 = std::move(at2.accel_m_s2);
      ref.title = std::move(at2.title);
    } catch (const At2Error& e) {
      fail(r + "/text", r + "/text: not a valid PEER NGA .AT2 file: " + e.what());
    }
    check_record_step(r + "/text", "DT", ref.dt_s, limits);
    check_record_length(r + "/text", ref.accel_m_s2.size(), limits);
  } else {
    reject_unknown_keys(body, r, {"kind", "format", "dt_s", "accel_m_s2", "scale", "conditioning"});
    ref.format = RecordFormat::kSamples;
    ref.dt_s = positive(body, r + "/dt_s", "s");
    check_record_step(r + "/dt_s", r + "/dt_s", ref.dt_s, limits);
    ref.accel_m_s2 = require<std::vector<double>>(body, r + "/accel_m_s2");
    check_record_length(r + "/accel_m_s2", ref.accel_m_s2.size(), limits);
  }
  const std::string samples_field = r + (format == RecordFormat::kAt2 ? "/text" : "/accel_m_s2");
  check_duration(samples_field, ref.duration_s(), limits);
  ref.scale = value_or<double>(body, r + "/scale", 1.0);
  if (!(ref.scale > 0.0)) {
    fail(r + "/scale", r + "/scale = " + fmt_num(ref.scale) + " must be > 0");
  }
  // The scaled samples must stay finite: 1e308 * 10 is infinity, not a reference.
  double peak = 0.0;
  for (double v : ref.accel_m_s2) peak = std::max(peak, std::abs(v));
  if (!std::isfinite(peak * ref.scale)) {
    fail(r + "/scale", r + "/scale = " + fmt_num(ref.scale) + " times the record's peak " +
                           fmt_num(peak) + " m/s^2 is not a finite number");
  }
  ref.conditioning = parse_conditioning(body, r + "/conditioning", ref.dt_s, ref.duration_s());
  return ref;
}

Reference parse_reference(const json& body, const SpecLimits& limits) {
  expect_object(body, "/reference");
  const std::string kind = one_of(body, "/reference/kind", {"random", "sine_sweep", "record"}, "");
  if (kind.empty()) throw_required("/reference/kind");
  if (kind == "random") return parse_random(body, limits);
  if (kind == "sine_sweep") return parse_sweep(body, limits);
  return parse_record(body, limits);
}

// controller/if_shaping (issue 19): the improved variant's IF preparation; absent keys keep the
// configured defaults.
void parse_if_shaping(const json& body, const std::string& p, const SpecLimits& limits,
                      control::IfShaping& s) {
  if (absent(body, p)) return;
  expect_object(body, p);
  reject_unknown_keys(body, p,
                      {"advance_samples", "smoothing_rel_halfwidth", "smoothing_from_hz",
                       "coherence_weighted", "fit_order", "f2_reference_velocity"});
  auto range = [&](const char* key, double& v, double lo, double hi, const char* unit) {
    const std::string q = p + "/" + key;
    v = value_or<double>(body, q, v);
    if (!(v >= lo) || !(v <= hi)) {
      fail(q, q + " = " + fmt_num(v) + unit + " must be in [" + fmt_num(lo) + ", " + fmt_num(hi) +
                  "]");
    }
  };
  range("advance_samples", s.advance_samples, 0.0, limits.max_advance_samples, "");
  range("smoothing_rel_halfwidth", s.smoothing_rel_halfwidth, 0.0, 0.5, "");
  range("smoothing_from_hz", s.smoothing_from_hz, 0.0, limits.nyquist_hz(), " Hz");
  s.coherence_weighted = value_or<bool>(body, p + "/coherence_weighted", s.coherence_weighted);
  s.fit_order = value_or<int>(body, p + "/fit_order", s.fit_order);
  s.f2_reference_velocity =
      value_or<bool>(body, p + "/f2_reference_velocity", s.f2_reference_velocity);
  if (s.fit_order != 0 && s.fit_order != 2) {
    fail(p + "/fit_order", p + "/fit_order = " + std::to_string(s.fit_order) +
                               " must be 0 (moving average) or 2 (local quadratic)");
  }
}

json to_json(const control::IfShaping& s) {
  return {{"advance_samples", s.advance_samples},
          {"smoothing_rel_halfwidth", s.smoothing_rel_halfwidth},
          {"smoothing_from_hz", s.smoothing_from_hz},
          {"coherence_weighted", s.coherence_weighted},
          {"fit_order", s.fit_order},
          {"f2_reference_velocity", s.f2_reference_velocity}};
}

bool same(const control::IfShaping& a, const control::IfShaping& b) {
  return a.advance_samples == b.advance_samples &&
         a.smoothing_rel_halfwidth == b.smoothing_rel_halfwidth &&
         a.smoothing_from_hz == b.smoothing_from_hz &&
         a.coherence_weighted == b.coherence_weighted && a.fit_order == b.fit_order &&
         a.f2_reference_velocity == b.f2_reference_velocity;
}

ControllerSpec parse_controller(const json& body, const SpecLimits& limits) {
  const std::string c = "/controller";
  expect_object(body, c);
  ControllerSpec out;
  auto& cfg = out.config;
  cfg.variant = limits.default_variant;
  cfg.tvc = limits.default_tvc_gains;
  cfg.velocity_crossover_hz = limits.default_velocity_crossover_hz;
  const auto kind = optional_enum<ControllerKind>(body, c + "/kind");
  if (!kind) throw_required(c + "/kind");
  cfg.kind = *kind;
  cfg.if_shaping = limits.default_if_shaping;
  auto parse_variant = [&] {
    cfg.variant = enum_field(body, c + "/variant", limits.default_variant);
    if (cfg.variant == Variant::kPaper && !absent(body, c + "/if_shaping")) {
      fail(c + "/if_shaping", c + "/if_shaping applies to the improved variant only");
    }
    parse_if_shaping(body, c + "/if_shaping", limits, cfg.if_shaping);
  };
  if (cfg.kind == ControllerKind::kFlTvc) {
    reject_unknown_keys(body, c,
                        {"kind", "variant", "tvc_gains", "velocity_crossover_hz", "if_shaping"});
    parse_variant();
    reject_unknown_keys(body, c + "/tvc_gains", {"kd", "kv", "ka"});
    const std::pair<const char*, double*> gains[] = {
        {"kd", &cfg.tvc.kd}, {"kv", &cfg.tvc.kv}, {"ka", &cfg.tvc.ka}};
    for (auto [key, dst] : gains) {
      const std::string p = c + "/tvc_gains/" + key;
      *dst = value_or<double>(body, p, *dst);
      if (!(*dst >= 0.0 && *dst <= limits.max_tvc_gain)) {
        fail(p,
             p + " = " + fmt_num(*dst) + " must be in [0, " + fmt_num(limits.max_tvc_gain) + "]");
      }
    }
    const std::string p = c + "/velocity_crossover_hz";
    cfg.velocity_crossover_hz = value_or<double>(body, p, cfg.velocity_crossover_hz);
    if (!(cfg.velocity_crossover_hz > 0.0)) {
      fail(p, p + " = " + fmt_num(cfg.velocity_crossover_hz) + " Hz must be > 0");
    }
    // rt::Job::prepare needs it well below the control rate: at most 1 % of it.
    const double max_crossover_hz = 0.01 / limits.dt_s;
    if (cfg.velocity_crossover_hz > max_crossover_hz) {
      fail(p, p + " = " + fmt_num(cfg.velocity_crossover_hz) + " Hz exceeds " +
                  fmt_num(max_crossover_hz) + " Hz (1 % of the control rate)");
    }
  } else if (cfg.kind == ControllerKind::kFl) {
    reject_unknown_keys(body, c, {"kind", "variant", "if_shaping"});
    parse_variant();
  } else if (cfg.kind == ControllerKind::kClassical) {
    reject_unknown_keys(body, c, {"kind", "iterations", "gain"});
    cfg.classical_iterations = value_or<int>(body, c + "/iterations", 1);
    if (cfg.classical_iterations < 1 || cfg.classical_iterations > limits.max_iterations) {
      fail(c + "/iterations", c + "/iterations = " + std::to_string(cfg.classical_iterations) +
                                  " must be in 1.." + std::to_string(limits.max_iterations));
    }
    cfg.classical_gain = value_or<double>(body, c + "/gain", 0.5);
    if (!(cfg.classical_gain > 0.0) || !(cfg.classical_gain < limits.max_gain)) {
      fail(c + "/gain", c + "/gain = " + fmt_num(cfg.classical_gain) + " must be in (0, " +
                            fmt_num(limits.max_gain) + ")");
    }
  } else {
    reject_unknown_keys(body, c, {"kind", "drive"});
    const std::string d = c + "/drive";
    if (absent(body, d)) throw_required(d);
    expect_object(body, d);
    reject_unknown_keys(body, d, {"dt_s", "samples_v"});
    out.drive.dt_s = positive(body, d + "/dt_s", "s");
    check_record_step(d + "/dt_s", d + "/dt_s", out.drive.dt_s, limits);
    out.drive.samples_v = require<std::vector<double>>(body, d + "/samples_v");
    check_record_length(d + "/samples_v", out.drive.samples_v.size(), limits);
    for (std::size_t i = 0; i < out.drive.samples_v.size(); ++i) {
      const double v = out.drive.samples_v[i];
      if (std::abs(v) > limits.valve_limit_v) {
        const std::string p = join_pointer(d + "/samples_v", i);
        fail(p, p + " = " + fmt_num(v) + " V is beyond the servovalve input limit +/-" +
                    fmt_num(limits.valve_limit_v) + " V");
      }
    }
    check_duration(d + "/samples_v",
                   out.drive.dt_s * static_cast<double>(out.drive.samples_v.size()), limits);
  }
  return out;
}

std::pair<double, double> parse_band(const json& body, const std::string& p,
                                     const SpecLimits& limits) {
  const auto band = require<std::vector<double>>(body, p);
  if (band.size() != 2) {
    fail(p, p + ": expected [low, high] in Hz, got " + std::to_string(band.size()) + " numbers");
  }
  check_below_nyquist(p + "/0", band[0], limits);
  check_below_nyquist(p + "/1", band[1], limits);
  if (!(band[1] > band[0])) {
    fail(p + "/1", p + " = [" + fmt_num(band[0]) + ", " + fmt_num(band[1]) +
                       "] Hz: the high edge must be above the low edge");
  }
  return {band[0], band[1]};
}

jobs::ResponseSpectrumCriterion parse_rs_criterion(const json& body, const SpecLimits& limits) {
  const std::string a = "/acceptance/response_spectrum";
  expect_object(body, a);
  reject_unknown_keys(
      body, a, {"damping_ratio", "band_hz", "lower_tolerance", "upper_tolerance", "required"});
  jobs::ResponseSpectrumCriterion c;
  c.damping_ratio = value_or<double>(body, a + "/damping_ratio", 0.05);
  if (!(c.damping_ratio > 0.0 && c.damping_ratio < 1.0)) {
    fail(a + "/damping_ratio",
         a + "/damping_ratio = " + fmt_num(c.damping_ratio) + " must be in (0, 1)");
  }
  if (!absent(body, a + "/band_hz")) {
    std::tie(c.band_lo_hz, c.band_hi_hz) = parse_band(body, a + "/band_hz", limits);
  }
  c.lower_tolerance = value_or<double>(body, a + "/lower_tolerance", -0.10);
  if (!(c.lower_tolerance > -1.0 && c.lower_tolerance <= 0.0)) {
    fail(a + "/lower_tolerance",
         a + "/lower_tolerance = " + fmt_num(c.lower_tolerance) + " must be in (-1, 0]");
  }
  c.upper_tolerance = value_or<double>(body, a + "/upper_tolerance", 0.30);
  if (!(c.upper_tolerance >= 0.0 && c.upper_tolerance <= 10.0)) {
    fail(a + "/upper_tolerance",
         a + "/upper_tolerance = " + fmt_num(c.upper_tolerance) + " must be in [0, 10]");
  }
  const std::string rq = a + "/required";
  if (const auto* v = find(body, rq); v && v->is_string()) {
    (void)one_of(body, rq, {"reference"}, "reference");
  } else if (v) {
    expect_object(body, rq);
    reject_unknown_keys(body, rq, {"freq_hz", "accel_m_s2"});
    c.required_freq_hz = require<std::vector<double>>(body, rq + "/freq_hz");
    c.required_accel_m_s2 = require<std::vector<double>>(body, rq + "/accel_m_s2");
    if (c.required_freq_hz.size() < 2 ||
        c.required_accel_m_s2.size() != c.required_freq_hz.size()) {
      fail(rq + "/accel_m_s2", rq + ": freq_hz and accel_m_s2 need the same length, at least 2");
    }
    for (std::size_t i = 0; i < c.required_freq_hz.size(); ++i) {
      const double f = c.required_freq_hz[i];
      if (!(f > 0.0) || (i > 0 && !(f > c.required_freq_hz[i - 1]))) {
        const std::string p = join_pointer(rq + "/freq_hz", i);
        fail(p, p + " = " + fmt_num(f) + " Hz: frequencies must be > 0 and increasing");
      }
      if (!(c.required_accel_m_s2[i] > 0.0)) {
        const std::string p = join_pointer(rq + "/accel_m_s2", i);
        fail(p, p + " = " + fmt_num(c.required_accel_m_s2[i]) + " m/s^2 must be > 0");
      }
    }
    if (c.required_freq_hz.front() > c.band_lo_hz || c.required_freq_hz.back() < c.band_hi_hz) {
      fail(rq + "/freq_hz", rq + "/freq_hz spans " + fmt_num(c.required_freq_hz.front()) + ".." +
                                fmt_num(c.required_freq_hz.back()) +
                                " Hz; it must cover the band " + fmt_num(c.band_lo_hz) + ".." +
                                fmt_num(c.band_hi_hz) + " Hz");
    }
  }
  return c;
}

jobs::PsdCriterion parse_psd_criterion(const json& body, const SpecLimits& limits) {
  const std::string a = "/acceptance/psd";
  expect_object(body, a);
  reject_unknown_keys(body, a, {"band_hz", "tolerance_db", "resolution_hz"});
  jobs::PsdCriterion c;
  std::tie(c.band_lo_hz, c.band_hi_hz) = parse_band(body, a + "/band_hz", limits);
  c.tolerance_db = value_or<double>(body, a + "/tolerance_db", 3.0);
  if (!(c.tolerance_db > 0.0 && c.tolerance_db <= 40.0)) {
    fail(a + "/tolerance_db",
         a + "/tolerance_db = " + fmt_num(c.tolerance_db) + " dB must be in (0, 40]");
  }
  c.resolution_hz = value_or<double>(body, a + "/resolution_hz", 0.5);
  if (!(c.resolution_hz >= 0.01 && c.resolution_hz <= c.band_hi_hz - c.band_lo_hz)) {
    fail(a + "/resolution_hz", a + "/resolution_hz = " + fmt_num(c.resolution_hz) +
                                   " Hz must be in [0.01, band width " +
                                   fmt_num(c.band_hi_hz - c.band_lo_hz) + "]");
  }
  return c;
}

Acceptance parse_acceptance(const json& body, const SpecLimits& limits) {
  const std::string a = "/acceptance";
  reject_unknown_keys(
      body, a, {"accel_error_rms_m_s2", "abort_accel_error_rms_m_s2", "response_spectrum", "psd"});
  Acceptance acc;
  for (auto [key, dst] :
       {std::pair{"accel_error_rms_m_s2", &acc.accel_error_rms_m_s2},
        std::pair{"abort_accel_error_rms_m_s2", &acc.abort_accel_error_rms_m_s2}}) {
    const std::string p = a + "/" + key;
    *dst = optional<double>(body, p);
    if (*dst && !(**dst > 0.0)) fail(p, p + " = " + fmt_num(**dst) + " m/s^2 must be > 0");
  }
  if (acc.accel_error_rms_m_s2 && acc.abort_accel_error_rms_m_s2 &&
      *acc.abort_accel_error_rms_m_s2 < *acc.accel_error_rms_m_s2) {
    fail(a + "/abort_accel_error_rms_m_s2",
         a + "/abort_accel_error_rms_m_s2 = " + fmt_num(*acc.abort_accel_error_rms_m_s2) +
             " m/s^2 is below the acceptance threshold " + fmt_num(*acc.accel_error_rms_m_s2) +
             " m/s^2");
  }
  if (!absent(body, a + "/response_spectrum"))
    acc.response_spectrum = parse_rs_criterion(body, limits);
  if (!absent(body, a + "/psd")) acc.psd = parse_psd_criterion(body, limits);
  return acc;
}

json to_json(const jobs::ResponseSpectrumCriterion& c) {
  json j = {{"damping_ratio", c.damping_ratio},
            {"band_hz", {c.band_lo_hz, c.band_hi_hz}},
            {"lower_tolerance", c.lower_tolerance},
            {"upper_tolerance", c.upper_tolerance}};
  if (c.required_freq_hz.empty()) {
    j["required"] = "reference";
  } else {
    j["required"] = {{"freq_hz", c.required_freq_hz}, {"accel_m_s2", c.required_accel_m_s2}};
  }
  return j;
}

json to_json(const jobs::PsdCriterion& c) {
  return {{"band_hz", {c.band_lo_hz, c.band_hi_hz}},
          {"tolerance_db", c.tolerance_db},
          {"resolution_hz", c.resolution_hz}};
}

json vector_json(const std::vector<double>& v) { return json(v); }

bool has_control(const std::string& s, bool allow_tab_newline) {
  for (unsigned char c : s) {
    if (allow_tab_newline && (c == '\t' || c == '\n' || c == '\r')) continue;
    if (c < 0x20 || c == 0x7F) return true;
  }
  return false;
}

}  // namespace

const char* to_string(ControllerKind kind) { return enum_name(kind); }
const char* to_string(Variant variant) { return enum_name(variant); }
const char* to_string(RandomWindow window) { return enum_name(window); }
const char* to_string(SweepLaw law) { return enum_name(law); }

bool operator==(const ControllerSpec& a, const ControllerSpec& b) {
  const auto& x = a.config;
  const auto& y = b.config;
  return x.kind == y.kind && x.variant == y.variant && x.tvc.kd == y.tvc.kd &&
         x.tvc.kv == y.tvc.kv && x.tvc.ka == y.tvc.ka &&
         x.classical_iterations == y.classical_iterations && x.classical_gain == y.classical_gain &&
         x.velocity_crossover_hz == y.velocity_crossover_hz && same(x.if_shaping, y.if_shaping) &&
         a.drive == b.drive;
}

bool operator==(const SpecDocument& a, const SpecDocument& b) {
  return a.name == b.name && a.description == b.description && a.reference == b.reference &&
         a.controller == b.controller && a.acceptance == b.acceptance && a.level_db == b.level_db;
}

SpecDocument parse_spec(const json& body, const SpecLimits& limits) {
  if (!body.is_object()) {
    throw validation("/", "the specification must be a JSON object");
  }
  reject_unknown_keys(body, "",
                      {"name", "description", "reference", "controller", "acceptance", "level_db"});
  SpecDocument spec;
  spec.name = require<std::string>(body, "/name");
  if (spec.name.find_first_not_of(" \t") == std::string::npos) {
    fail("/name", "/name must not be blank");
  }
  if (spec.name.size() > limits.max_name_chars) {
    fail("/name", "/name is " + std::to_string(spec.name.size()) + " characters, at most " +
                      std::to_string(limits.max_name_chars) + " allowed");
  }
  if (has_control(spec.name, false)) fail("/name", "/name must not hold control characters");
  spec.description = value_or<std::string>(body, "/description", "");
  if (spec.description.size() > 10000) {
    fail("/description", "/description is " + std::to_string(spec.description.size()) +
                             " bytes, at most 10000 allowed");
  }
  if (has_control(spec.description, true)) {
    fail("/description",
         "/description must not hold control characters (tab and newline are "
         "fine)");
  }
  if (absent(body, "/controller")) throw_required("/controller");
  spec.controller = parse_controller(body, limits);
  const bool open_loop = spec.controller.config.kind == ControllerKind::kOpenLoop;
  if (absent(body, "/reference")) {
    if (!open_loop) throw_required("/reference");
  } else {
    spec.reference = parse_reference(body, limits);
  }
  spec.acceptance = parse_acceptance(body, limits);
  spec.level_db = value_or<double>(body, "/level_db", 0.0);
  if (spec.level_db < limits.min_level_db || spec.level_db > limits.max_level_db) {
    fail("/level_db", "/level_db = " + fmt_num(spec.level_db) + " dB is outside [" +
                          fmt_num(limits.min_level_db) + ", " + fmt_num(limits.max_level_db) + "]");
  }
  return spec;
}

json to_json(const SpecDocument& spec) {
  json j;
  j["name"] = spec.name;
  j["description"] = spec.description;
  if (spec.reference) {
    j["reference"] = std::visit(
        [](const auto& r) -> json {
          using T = std::decay_t<decltype(r)>;
          if constexpr (std::is_same_v<T, RandomReference>) {
            json o = {{"kind", "random"},
                      {"band_hz", {r.band_lo_hz, r.band_hi_hz}},
                      {"duration_s", r.duration_s},
                      {"seed", r.seed},
                      {"window", to_string(r.window)}};
            if (r.peak_accel_m_s2) o["peak_accel_m_s2"] = *r.peak_accel_m_s2;
            if (r.rms_accel_m_s2) o["rms_accel_m_s2"] = *r.rms_accel_m_s2;
            return o;
          } else if constexpr (std::is_same_v<T, SineSweepReference>) {
            return {{"kind", "sine_sweep"},
                    {"f0_hz", r.f0_hz},
                    {"f1_hz", r.f1_hz},
                    {"duration_s", r.duration_s},
                    {"amplitude_m_s2", r.amplitude_m_s2},
                    {"sweep", to_string(r.sweep)}};
          } else {
            if (r.format == RecordFormat::kAt2) {
              return {{"kind", "record"},
                      {"format", "at2"},
                      {"text", r.at2_text},
                      {"scale", r.scale},
                      {"conditioning", to_json(r.conditioning)}};
            }
            return {{"kind", "record"}, {"format", "samples"},
                    {"dt_s", r.dt_s},   {"accel_m_s2", vector_json(r.accel_m_s2)},
                    {"scale", r.scale}, {"conditioning", to_json(r.conditioning)}};
          }
        },
        *spec.reference);
  } else {
    j["reference"] = nullptr;
  }
  const auto& c = spec.controller.config;
  json ctl = {{"kind", to_string(c.kind)}};
  switch (c.kind) {
    case ControllerKind::kFlTvc:
      ctl["variant"] = to_string(c.variant);
      ctl["tvc_gains"] = {{"kd", c.tvc.kd}, {"kv", c.tvc.kv}, {"ka", c.tvc.ka}};
      ctl["velocity_crossover_hz"] = c.velocity_crossover_hz;
      if (c.variant == Variant::kImproved) ctl["if_shaping"] = to_json(c.if_shaping);
      break;
    case ControllerKind::kFl:
      ctl["variant"] = to_string(c.variant);
      if (c.variant == Variant::kImproved) ctl["if_shaping"] = to_json(c.if_shaping);
      break;
    case ControllerKind::kClassical:
      ctl["iterations"] = c.classical_iterations;
      ctl["gain"] = c.classical_gain;
      break;
    case ControllerKind::kOpenLoop:
      ctl["drive"] = {{"dt_s", spec.controller.drive.dt_s},
                      {"samples_v", vector_json(spec.controller.drive.samples_v)}};
      break;
  }
  j["controller"] = std::move(ctl);
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  j["acceptance"] = {
      {"accel_error_rms_m_s2", opt(spec.acceptance.accel_error_rms_m_s2)},
      {"abort_accel_error_rms_m_s2", opt(spec.acceptance.abort_accel_error_rms_m_s2)}};
  // The new criteria appear only when given, so older specs normalise as before.
  if (spec.acceptance.response_spectrum)
    j["acceptance"]["response_spectrum"] = to_json(*spec.acceptance.response_spectrum);
  if (spec.acceptance.psd) j["acceptance"]["psd"] = to_json(*spec.acceptance.psd);
  j["level_db"] = spec.level_db;
  return j;
}

json strip_bulky(const json& spec_json) {
  json out = spec_json;
  if (out.contains("reference") && out["reference"].is_object()) {
    auto& r = out["reference"];
    if (r.contains("accel_m_s2") && r["accel_m_s2"].is_array()) {
      r["samples"] = r["accel_m_s2"].size();
      r.erase("accel_m_s2");
    }
    if (r.contains("text") && r["text"].is_string()) {
      r["text_bytes"] = r["text"].get_ref<const std::string&>().size();
      r.erase("text");
    }
  }
  if (out.contains("controller") && out["controller"].is_object() &&
      out["controller"].contains("drive") && out["controller"]["drive"].is_object()) {
    auto& d = out["controller"]["drive"];
    if (d.contains("samples_v") && d["samples_v"].is_array()) {
      d["samples"] = d["samples_v"].size();
      d.erase("samples_v");
    }
  }
  return out;
}

double level_gain(double level_db) { return std::pow(10.0, level_db / 20.0); }

ReferenceSummary summarize_reference(double dt_s, const std::vector<double>& accel,
                                     const std::vector<double>& velocity,
                                     const std::vector<double>& displacement) {
  if (!(dt_s > 0.0)) {
    throw std::invalid_argument("summarize_reference: dt_s = " + fmt_num(dt_s) + " must be > 0");
  }
  if ((!velocity.empty() && velocity.size() != accel.size()) ||
      (!displacement.empty() && displacement.size() != accel.size())) {
    throw std::invalid_argument("summarize_reference: lengths differ (accel " +
                                std::to_string(accel.size()) + ", velocity " +
                                std::to_string(velocity.size()) + ", displacement " +
                                std::to_string(displacement.size()) + ")");
  }
  // A NaN must not vanish in std::max (max(m, NaN) is m): any non-finite sample makes the peak
  // non-finite, which check_reference_physics refuses.
  auto peak = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) {
      if (!std::isfinite(x)) return std::numeric_limits<double>::infinity();
      m = std::max(m, std::abs(x));
    }
    return m;
  };
  ReferenceSummary s;
  s.dt_s = dt_s;
  s.samples = accel.size();
  s.duration_s = dt_s * static_cast<double>(accel.size());
  s.peak_accel_m_s2 = peak(accel);
  double sq = 0.0;
  for (double x : accel) sq += x * x;
  s.rms_accel_m_s2 = accel.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(accel.size()));
  s.peak_velocity_m_s = peak(velocity);
  s.peak_displacement_m = peak(displacement);
  return s;
}

void check_reference_physics(const SpecDocument& spec, const ReferenceSummary& summary,
                             const SpecLimits& limits) {
  const double gain = level_gain(spec.level_db);
  for (double v : {summary.duration_s, summary.peak_accel_m_s2, summary.rms_accel_m_s2,
                   summary.peak_velocity_m_s, summary.peak_displacement_m}) {
    if (!std::isfinite(v)) {
      throw validation("/reference", "the reference as played is not finite (peak acceleration " +
                                         fmt_num(summary.peak_accel_m_s2) +
                                         " m/s^2, displacement " +
                                         fmt_num(summary.peak_displacement_m) +
                                         " m): its amplitude, scale or level overflows");
    }
  }
  if (summary.duration_s < limits.min_played_duration_s) {
    throw validation("/reference", "the reference as played lasts " + fmt_num(summary.duration_s) +
                                       " s, shorter than its fade-in "
                                       "and fade-out together (" +
                                       fmt_num(limits.min_played_duration_s) + " s)");
  }
  auto check = [&](double peak, double limit, const char* what, const char* unit) {
    if (!(peak <= limit)) {
      const double factor = limit / peak;
      // If the unscaled reference fits, the level raised it over: name level_db.
      const bool level_is_cause = gain > 1.0 && peak / gain <= limit;
      const std::string field = level_is_cause ? "/level_db" : "/reference";
      throw validation(field, std::string("peak ") + what + " of the reference " + fmt_num(peak) +
                                  " " + unit + " (at level_db " + fmt_num(spec.level_db) +
                                  ") exceeds the limit " + fmt_num(limit) + " " + unit +
                                  "; scale it by at most " + fmt_num(factor) + " (" +
                                  fmt_num(20.0 * std::log10(factor)) + " dB)");
    }
  };
  // The actuator cannot give more than (Ps - PR) * Aw to the lightest moving mass.
  if (limits.max_accel_m_s2 > 0.0)
    check(summary.peak_accel_m_s2, limits.max_accel_m_s2, "acceleration", "m/s^2");
  check(summary.peak_displacement_m, limits.stroke_limit_m, "displacement", "m");
  check(summary.peak_velocity_m_s, limits.velocity_limit_m_s, "velocity", "m/s");
}

json to_json(const ReferenceSummary& s) {
  json j = {{"duration_s", s.duration_s},
            {"dt_s", s.dt_s},
            {"samples", s.samples},
            {"peak_accel_m_s2", s.peak_accel_m_s2},
            {"rms_accel_m_s2", s.rms_accel_m_s2},
            {"peak_velocity_m_s", s.peak_velocity_m_s},
            {"peak_displacement_m", s.peak_displacement_m}};
  if (s.conditioning) j["conditioning"] = to_json(*s.conditioning);
  return j;
}

}  // namespace shakelab::api

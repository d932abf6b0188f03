#include "api/conditioning.hpp"

#include <cmath>

#include "api/enum_json.hpp"
#include "api/enum_tables.hpp"
#include "api/json_body.hpp"
#include "api/problem.hpp"

namespace shakelab::api {

const char* to_string(ConditioningMode m) { return enum_name(m); }

RecordConditioning parse_conditioning(const nlohmann::json& body, const std::string& c,
                                      double record_dt_s, double duration_s) {
  RecordConditioning out;
  if (absent(body, c)) return out;
  expect_object(body, c);
  reject_unknown_keys(body, c, {"mode", "baseline", "highpass_hz", "taper_s"});
  out.mode = enum_field(body, c + "/mode", ConditioningMode::kNone);
  out.baseline = enum_field(body, c + "/baseline", signal::Baseline::kLinear);
  const std::string hp = c + "/highpass_hz";
  if (const auto* v = find(body, hp); v && !v->is_string()) {
    const double f = require<double>(body, hp);
    const double nyq = 0.5 / record_dt_s;
    if (!(f > 0.0) || !(f < nyq)) {
      throw validation(hp, hp + " = " + fmt_num(f) + " Hz must be > 0 and below the record's " +
                               "Nyquist frequency " + fmt_num(nyq) + " Hz, or \"auto\"");
    }
    out.highpass_hz = f;
  } else if (v) {
    (void)one_of(body, hp, {"auto"}, "auto");
  }
  const std::string t = c + "/taper_s";
  out.taper_s = value_or<double>(body, t, 1.0);
  // The tapers act only when conditioning is on; a record shorter than twice the default
  // taper must still be valid as given.
  if (!(out.taper_s > 0.0) ||
      (out.mode == ConditioningMode::kAuto && !(2.0 * out.taper_s <= duration_s))) {
    throw validation(t, t + " = " + fmt_num(out.taper_s) + " s must be > 0 and at most half " +
                            "the record (" + fmt_num(0.5 * duration_s) + " s)");
  }
  return out;
}

nlohmann::json to_json(const RecordConditioning& c) {
  return {{"mode", to_string(c.mode)},
          {"baseline", enum_name(c.baseline)},
          {"highpass_hz", c.highpass_hz ? nlohmann::json(*c.highpass_hz) : nlohmann::json("auto")},
          {"taper_s", c.taper_s}};
}

nlohmann::json to_json(const ConditioningSummary& sum) {
  const auto& s = sum.report;
  return {{"mode", to_string(sum.requested.mode)},
          {"baseline", enum_name(sum.requested.baseline)},
          {"taper_s", sum.requested.taper_s},
          {"highpass_auto", s.highpass_auto},
          {"highpass_fits", s.highpass_fits},
          {"highpass_hz", s.highpass_hz},
          {"rms_accel_change_rel", s.rms_accel_change_rel},
          {"accel_difference_rms_rel", s.accel_difference_rms_rel},
          {"spectrum_change_max_rel", s.spectrum_change_max_rel},
          {"spectrum_change_at_hz", s.spectrum_change_at_hz},
          {"original",
           {{"peak_accel_m_s2", s.original_peak_accel_m_s2},
            {"peak_velocity_m_s", s.original_peak_velocity_m_s},
            {"peak_displacement_m", s.original_peak_displacement_m}}}};
}
}  // namespace shakelab::api

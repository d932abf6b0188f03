#include "api/identification_request.hpp"

#include <algorithm>
#include <cmath>

#include "api/enum_json.hpp"
#include "api/json_body.hpp"
#include "engine/enum_tables.hpp"
#include "api/problem.hpp"

namespace shakelab::api {
namespace {
using nlohmann::json;
[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw validation(field, message);
}
}  // namespace

const char* to_string(sysid::Estimator estimator) { return enum_name(estimator); }

const char* to_string(sysid::ExcitationKind excitation) { return enum_name(excitation); }

SimulationOptions parse_simulation(const json& body, const std::string& p) {
  SimulationOptions sim;
  if (absent(body, p)) return sim;
  expect_object(body, p);
  reject_unknown_keys(body, p, {"noise", "seed"});
  sim.noise = value_or<bool>(body, p + "/noise", false);
  sim.seed = value_or<std::uint64_t>(body, p + "/seed", 1);
  return sim;
}

json to_json(const SimulationOptions& s) { return {{"noise", s.noise}, {"seed", s.seed}}; }

IdentificationRequest parse_identification_request(const json& body,
                                                   const sysid::IdentificationSettings& defaults,
                                                   const IdentificationLimits& limits) {
  if (!body.is_null() && !body.is_object()) {
    throw validation("/", "the identification request must be a JSON object");
  }
  reject_unknown_keys(body, "",
                      {"blocks", "block_duration_s", "band_hz", "amplitude_v", "estimator",
                       "duty_cycle", "coherence_floor", "seed", "simulation", "excitation",
                       "shaped_corner_hz", "rest_duration_s", "auto_h1_bias_threshold"});
  IdentificationRequest req;
  auto& s = req.settings;
  s = defaults;
  s.blocks = value_or<int>(body, "/blocks", s.blocks);
  if (s.blocks < 1 || s.blocks > limits.max_blocks) {
    fail("/blocks", "/blocks = " + std::to_string(s.blocks) + " must be in 1.." +
                        std::to_string(limits.max_blocks));
  }
  s.block_duration_s = value_or<double>(body, "/block_duration_s", s.block_duration_s);
  if (!(s.block_duration_s > 0.0) || s.block_duration_s > limits.max_block_duration_s) {
    fail("/block_duration_s", "/block_duration_s = " + fmt_num(s.block_duration_s) +
                                  " s must be in (0, " + fmt_num(limits.max_block_duration_s) +
                                  "]");
  }
  if (auto band = optional<std::vector<double>>(body, "/band_hz")) {
    if (band->size() != 2) {
      fail("/band_hz", "/band_hz: expected [low, high] in Hz, got " + std::to_string(band->size()) +
                           " numbers");
    }
    s.band_lo_hz = (*band)[0];
    s.band_hi_hz = (*band)[1];
  }
  const double nyquist = 0.5 / limits.dt_s;
  const double band[2] = {s.band_lo_hz, s.band_hi_hz};
  for (int i = 0; i < 2; ++i) {
    const std::string p = "/band_hz/" + std::to_string(i);
    if (!(band[i] > 0.0) || !(band[i] < nyquist)) {
      fail(p, p + " = " + fmt_num(band[i]) + " Hz must be in (0, " + fmt_num(nyquist) +
                  ") (the Nyquist frequency)");
    }
  }
  if (!(s.band_hi_hz > s.band_lo_hz)) {
    fail("/band_hz/1", "/band_hz = [" + fmt_num(s.band_lo_hz) + ", " + fmt_num(s.band_hi_hz) +
                           "] Hz: the band must be increasing");
  }
  s.amplitude_v = value_or<double>(body, "/amplitude_v", s.amplitude_v);
  if (!(s.amplitude_v > 0.0) || s.amplitude_v > limits.max_amplitude_v) {
    fail("/amplitude_v", "/amplitude_v = " + fmt_num(s.amplitude_v) + " V must be in (0, " +
                             fmt_num(limits.max_amplitude_v) + "]");
  }
  s.estimator = enum_field(body, "/estimator", s.estimator);
  s.excitation = enum_field(body, "/excitation", s.excitation);
  s.shaped_corner_hz = value_or<double>(body, "/shaped_corner_hz", s.shaped_corner_hz);
  if (!(s.shaped_corner_hz > 0.0) || !(s.shaped_corner_hz < nyquist)) {
    fail("/shaped_corner_hz", "/shaped_corner_hz = " + fmt_num(s.shaped_corner_hz) +
                                  " Hz must be in (0, " + fmt_num(nyquist) + ")");
  }
  s.rest_duration_s = value_or<double>(body, "/rest_duration_s", s.rest_duration_s);
  if (!(s.rest_duration_s >= 0.0) || s.rest_duration_s > limits.max_rest_duration_s ||
      (s.rest_duration_s > 0.0 && s.rest_duration_s < 64.0 * limits.dt_s)) {
    fail("/rest_duration_s", "/rest_duration_s = " + fmt_num(s.rest_duration_s) +
                                 " s must be 0 (no noise floor) or in [" +
                                 fmt_num(64.0 * limits.dt_s) + ", " +
                                 fmt_num(limits.max_rest_duration_s) + "]");
  }
  s.auto_h1_bias_threshold =
      value_or<double>(body, "/auto_h1_bias_threshold", s.auto_h1_bias_threshold);
  if (!(s.auto_h1_bias_threshold > 0.0) || s.auto_h1_bias_threshold > 1.0) {
    fail("/auto_h1_bias_threshold",
         "/auto_h1_bias_threshold = " + fmt_num(s.auto_h1_bias_threshold) + " must be in (0, 1]");
  }
  s.duty_cycle = value_or<double>(body, "/duty_cycle", s.duty_cycle);
  if (!(s.duty_cycle > 0.0) || s.duty_cycle > 1.0) {
    fail("/duty_cycle", "/duty_cycle = " + fmt_num(s.duty_cycle) + " must be in (0, 1]");
  }
  // A block must be long enough for the band: at least 16 samples (the engine's minimum) and
  // at least kMinBandBins frequency bins of 1/block_duration_s inside the band, or the FRF
  // has nothing to estimate; and the excited part of each block needs 16 samples too (a
  // duty cycle of 1e-9 excites nothing and the excitation becomes 0/0).
  constexpr double kMinBandBins = 8.0;
  const double block_samples = s.block_duration_s / limits.dt_s;
  const double bins = s.block_duration_s * (s.band_hi_hz - s.band_lo_hz);
  if (block_samples < 16.0 || bins < kMinBandBins) {
    const double need = std::max(16.0 * limits.dt_s, kMinBandBins / (s.band_hi_hz - s.band_lo_hz));
    fail("/block_duration_s", "/block_duration_s = " + fmt_num(s.block_duration_s) +
                                  " s is too short for the band [" + fmt_num(s.band_lo_hz) + ", " +
                                  fmt_num(s.band_hi_hz) + "] Hz: a block needs at least " +
                                  fmt_num(need) + " s (16 samples and 8 frequency bins in band)");
  }
  if (s.duty_cycle * block_samples < 16.0) {
    fail("/duty_cycle", "/duty_cycle = " + fmt_num(s.duty_cycle) + " excites " +
                            fmt_num(std::round(s.duty_cycle * block_samples)) +
                            " samples of each block; at least 16 are needed (duty_cycle >= " +
                            fmt_num(16.0 / block_samples) + ")");
  }
  s.coherence_floor = value_or<double>(body, "/coherence_floor", s.coherence_floor);
  if (!(s.coherence_floor >= 0.0) || !(s.coherence_floor < 1.0)) {
    fail("/coherence_floor",
         "/coherence_floor = " + fmt_num(s.coherence_floor) + " must be in [0, 1)");
  }
  s.seed = value_or<std::uint64_t>(body, "/seed", s.seed);
  req.simulation_given = !absent(body, "/simulation");
  req.simulation = parse_simulation(body, "/simulation");
  return req;
}

json to_json(const IdentificationRequest& r) {
  const auto& s = r.settings;
  return {{"blocks", s.blocks},
          {"block_duration_s", s.block_duration_s},
          {"band_hz", {s.band_lo_hz, s.band_hi_hz}},
          {"amplitude_v", s.amplitude_v},
          {"estimator", to_string(s.estimator)},
          {"duty_cycle", s.duty_cycle},
          {"coherence_floor", s.coherence_floor},
          {"seed", s.seed},
          {"excitation", to_string(s.excitation)},
          {"shaped_corner_hz", s.shaped_corner_hz},
          {"rest_duration_s", s.rest_duration_s},
          {"auto_h1_bias_threshold", s.auto_h1_bias_threshold},
          {"simulation", to_json(r.simulation)}};
}

}  // namespace shakelab::api

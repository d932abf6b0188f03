#pragma once
/// @file Body of POST /api/v1/identifications (CONTRACT.md). Every field is optional; defaults
/// come from the configured sysid::IdentificationSettings. Not real-time code.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "engine/sysid/identification_result.hpp"

namespace shakelab::api {

/// Options that only mean something on the simulated plant.
struct SimulationOptions {
  bool noise = false;      ///< sensor and valve noise of Table 1 on or off
  std::uint64_t seed = 1;  ///< seed of the noise generators
  bool operator==(const SimulationOptions&) const = default;
};

struct IdentificationRequest {
  sysid::IdentificationSettings settings;
  SimulationOptions simulation;
  bool simulation_given = false;  ///< the body had a "simulation" block (409 on hardware)
};

struct IdentificationLimits {
  double dt_s = 1e-4;  ///< control period; Nyquist = 1 / (2 dt_s)
  int max_blocks = 64;
  double max_block_duration_s = 120.0;
  double max_amplitude_v = 1.0;
  double max_rest_duration_s = 60.0;
};

/// Parses {"blocks","block_duration_s","band_hz","amplitude_v","estimator","duty_cycle",
/// "coherence_floor","seed","excitation","shaped_corner_hz","rest_duration_s",
/// "auto_h1_bias_threshold","simulation":{"noise","seed"}}; null or an empty body = defaults.
/// 422 naming the field: blocks 1..64, block_duration_s in (0, 120], band_hz increasing within
/// (0, Nyquist), amplitude_v in (0, 1], duty_cycle in (0, 1], coherence_floor in [0, 1),
/// estimator h1|h2|hv|auto, excitation flat|shaped, shaped_corner_hz in (0, Nyquist),
/// rest_duration_s 0 or in [64 dt, 60], auto_h1_bias_threshold in (0, 1], unknown keys.
[[nodiscard]] IdentificationRequest parse_identification_request(
    const nlohmann::json& body, const sysid::IdentificationSettings& defaults,
    const IdentificationLimits& limits = {});

/// Normalised request (defaults filled), what GET /identifications/{id} shows as "request".
[[nodiscard]] nlohmann::json to_json(const IdentificationRequest& request);

[[nodiscard]] const char* to_string(sysid::Estimator estimator);
[[nodiscard]] const char* to_string(sysid::ExcitationKind excitation);

/// 422 at `pointer` unless the value is absent/null or an object {"noise": bool, "seed": uint}.
[[nodiscard]] SimulationOptions parse_simulation(const nlohmann::json& body,
                                                 const std::string& pointer);
[[nodiscard]] nlohmann::json to_json(const SimulationOptions& simulation);

}  // namespace shakelab::api

#pragma once
/// @file Body of POST /api/v1/runs (CONTRACT.md). Not real-time code.
#include <cstdint>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/identification_request.hpp"
#include "engine/rt/pacing.hpp"

namespace shakelab::api {

struct RunRequest {
  std::int64_t spec_id = 0;
  std::optional<std::int64_t> identification_id;  ///< absent = the approved one
  std::optional<SimulationOptions> simulation;    ///< present -> 409 on a hardware plant
  std::optional<rt::Pacing> pace;                 ///< absent = the server's configured pace
  /// Level of this run, dB (absent = the spec's level_db), in [kMinRunLevelDb, kMaxRunLevelDb].
  std::optional<double> level_db;
  /// Levels (dB) of the low-level pre-runs that refine an FL drive before this run, in order
  /// (`"pre_runs": [{"level_db": -12}, {"level_db": -6}]`), at most kMaxPreRuns.
  std::vector<double> pre_run_levels_db;
};

inline constexpr std::size_t kMaxPreRuns = 4;

inline constexpr double kMinRunLevelDb = -40.0;
inline constexpr double kMaxRunLevelDb = 12.0;

/// Parses {"spec_id": N (required, >= 1), "identification_id": M (>= 1), "simulation":
/// {"noise","seed"}, "pace": "fast|realtime", "level_db": L}; 422 naming the field.
[[nodiscard]] RunRequest parse_run_request(const nlohmann::json& body);

/// Normalised request (simulation/pace/identification_id null when not given).
[[nodiscard]] nlohmann::json to_json(const RunRequest& request);

}  // namespace shakelab::api

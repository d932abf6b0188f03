#pragma once
/// @file GET /api/v1/specs/{id}/prediction (CONTRACT.md): its strict query and the JSON of the
/// engine's feasibility prediction (engine/jobs/prediction.hpp). Not real-time code.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/jobs/prediction.hpp"

namespace shakelab::api {

struct PredictionQuery {
  std::optional<std::int64_t> identification_id;  ///< absent = the approved one
  std::optional<double> level_db;                 ///< absent = the spec's
};

/// Parses the raw query values (empty = absent). identification_id: a positive integer, the
/// whole string; level_db: a finite number in [-40, 12]. 422 naming query.<name>.
[[nodiscard]] PredictionQuery parse_prediction_query(const std::string& identification_id,
                                                     const std::string& level_db);

/// {"feasible","limiting","max_feasible_level_db","level_db","identification_id",
///  "quantities":{name:{"peak","limit","margin","unit","at_s"}},
///  "tracking_error":{"rms_m_s2","rel"}}
[[nodiscard]] nlohmann::json to_json(const jobs::Prediction& p, double level_db,
                                     std::int64_t identification_id);

/// One sentence naming the quantity that fails, for a 422 of POST /runs.
[[nodiscard]] std::string infeasible_detail(const jobs::Prediction& p, double level_db);

}  // namespace shakelab::api

#pragma once
/// @file The lab's feasibility prediction (issue 15): GET /api/v1/specs/{id}/prediction and the
/// refusal of POST /runs for a reference the table cannot play. The physics is the engine's
/// (jobs::predict_run); this file gathers its inputs from the spec, the identification and the
/// configuration. Any thread; reads only.
#include <cstdint>
#include <optional>

#include <nlohmann/json.hpp>

#include "api/prediction_view.hpp"
#include "api/spec.hpp"
#include "engine/jobs/prediction.hpp"
#include "server/config/config.hpp"
#include "server/lab/identification_cache.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

class Predictor {
 public:
  Predictor(const Config& cfg, storage::Archive& archive,
            const IdentificationCache& identifications)
      : cfg_(cfg), archive_(archive), identifications_(identifications) {}

  /// The prediction of a spec's reference at a level (nullopt: no reference or not an FL
  /// controller, for which no model of the closed loop exists).
  [[nodiscard]] std::optional<jobs::Prediction> predict(const api::SpecDocument& spec,
                                                        const sysid::IdentificationResult& ident,
                                                        double level_db) const;
  /// GET /api/v1/specs/{id}/prediction: 404 unknown spec or identification, 409 without a
  /// reference, an FL controller or an approved (or given) completed identification.
  [[nodiscard]] nlohmann::json json(std::int64_t spec_id, const api::PredictionQuery& q) const;
  /// 422 when the prediction of `spec` (at its level_db) with the given or approved
  /// identification is infeasible, naming the quantity; nothing when no prediction can be made
  /// (POST /runs then answers its own 404/409).
  void refuse_infeasible(const api::SpecDocument& spec, std::optional<std::int64_t> ident) const;

 private:
  const Config& cfg_;
  storage::Archive& archive_;
  const IdentificationCache& identifications_;
};

}  // namespace shakelab::server::lab

#include "server/lab/prediction.hpp"

#include "api/engine_reference.hpp"
#include "api/problem.hpp"
#include "engine/jobs/played_reference.hpp"
#include "server/lab/settings.hpp"

namespace shakelab::server::lab {
namespace {

bool predictable(const api::SpecDocument& spec) {
  const auto kind = spec.controller.config.kind;
  return spec.reference &&
         (kind == control::ControllerKind::kFlTvc || kind == control::ControllerKind::kFl);
}

}  // namespace

std::optional<jobs::Prediction> Predictor::predict(const api::SpecDocument& spec,
                                                   const sysid::IdentificationResult& ident,
                                                   double level_db) const {
  if (!predictable(spec)) return std::nullopt;
  const double dt = cfg_.plant.dt_s;
  const auto ref = api::built_reference(spec, dt, spec_limits(cfg_));
  // What the run will play (jobs::played_reference: as given when it rests at both ends, else
  // faded rest-to-rest), not the record as given: a record that starts moving is faded in.
  auto played =
      jobs::played_reference(ref.a_m_s2, dt, cfg_.controller.fade_in_s, cfg_.controller.fade_out_s,
                             cfg_.controller.rest_tolerance, ref.band.lo_hz, ref.band.hi_hz);
  const double g = api::level_gain(level_db);
  for (double& v : played.a_m_s2) v *= g;
  jobs::PredictionLimits lim;
  lim.interlocks = interlock_limits(cfg_);
  lim.accel_noise_rms_m_s2 = cfg_.plant.sensors.noise_rms_v * cfg_.plant.sensors.accel_gain_m_s2_v;
  control::TvcGains gains = spec.controller.config.tvc;
  if (spec.controller.config.kind == control::ControllerKind::kFl) gains = {0.0, 0.0, 0.0};
  return jobs::predict_run(played.a_m_s2, ident, jobs::KnownPlant::from(cfg_.plant), lim, gains);
}

nlohmann::json Predictor::json(std::int64_t spec_id, const api::PredictionQuery& q) const {
  const auto srec = archive_.specs().get(spec_id);
  if (!srec) throw api::not_found("spec " + std::to_string(spec_id) + " does not exist");
  const auto spec = api::parse_spec(nlohmann::json::parse(srec->document), spec_limits(cfg_));
  if (!predictable(spec)) {
    throw api::conflict(std::string("the prediction needs a reference and an fl or fl_tvc ") +
                        "controller; spec " + std::to_string(spec_id) + " has controller " +
                        api::to_string(spec.controller.config.kind));
  }
  std::optional<std::int64_t> ident_id = q.identification_id;
  if (!ident_id) ident_id = archive_.identifications().approved_id();
  if (!ident_id) {
    throw api::conflict(
        "the prediction needs an identification and none is approved; pass "
        "?identification_id=N or approve one");
  }
  const auto ident = identifications_.get(*ident_id);  // 404 / 409
  const double level = q.level_db.value_or(spec.level_db);
  return api::to_json(*predict(spec, *ident, level), level, *ident_id);
}

void Predictor::refuse_infeasible(const api::SpecDocument& spec,
                                  std::optional<std::int64_t> ident_id) const {
  if (!predictable(spec)) return;
  if (!ident_id) ident_id = archive_.identifications().approved_id();
  if (!ident_id) return;
  std::shared_ptr<const sysid::IdentificationResult> ident;
  try {
    ident = identifications_.get(*ident_id);
  } catch (const api::ApiError&) {
    return;  // unknown or unfinished: start_run answers 404/409 itself
  }
  const auto p = predict(spec, *ident, spec.level_db);
  if (!p || p->feasible) return;
  // A lower level that fits is the remedy: name level_db; otherwise the spec itself.
  throw api::validation(p->max_feasible_level_db > -40.0 ? "/level_db" : "/spec_id",
                        api::infeasible_detail(*p, spec.level_db));
}

}  // namespace shakelab::server::lab

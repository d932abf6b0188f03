#include "api/prediction_view.hpp"

#include <charconv>
#include <cmath>

#include "api/json_body.hpp"
#include "api/problem.hpp"
#include "api/run_request.hpp"

namespace shakelab::api {

PredictionQuery parse_prediction_query(const std::string& ident, const std::string& level) {
  PredictionQuery q;
  if (!ident.empty()) {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(ident.data(), ident.data() + ident.size(), v);
    if (ec != std::errc() || p != ident.data() + ident.size() || v < 1) {
      throw validation("query.identification_id",
                       "identification_id must be a positive integer, got '" + ident + "'");
    }
    q.identification_id = v;
  }
  if (!level.empty()) {
    double v = 0.0;
    const auto [p, ec] = std::from_chars(level.data(), level.data() + level.size(), v);
    if (ec != std::errc() || p != level.data() + level.size() || !std::isfinite(v) ||
        v < kMinRunLevelDb || v > kMaxRunLevelDb) {
      throw validation("query.level_db", "level_db must be a number in [" +
                                             fmt_num(kMinRunLevelDb) + ", " +
                                             fmt_num(kMaxRunLevelDb) + "] dB");
    }
    q.level_db = v;
  }
  return q;
}

nlohmann::json to_json(const jobs::Prediction& p, double level_db, std::int64_t ident_id) {
  nlohmann::json q = nlohmann::json::object();
  for (const auto& x : p.quantities) {
    q[x.name] = {{"peak", x.peak},
                 {"limit", x.limit},
                 {"margin", std::isfinite(x.margin) ? nlohmann::json(x.margin) : nlohmann::json()},
                 {"unit", x.unit},
                 {"at_s", x.at_s}};
    if (!x.reason.empty()) q[x.name]["reason"] = x.reason;
  }
  return {
      {"feasible", p.feasible},
      {"limiting", p.limiting},
      {"max_feasible_level_db", p.max_feasible_level_db + level_db},
      {"level_db", level_db},
      {"identification_id", ident_id},
      {"quantities", std::move(q)},
      {"tracking_error", {{"rms_m_s2", p.tracking_error_rms_m_s2}, {"rel", p.tracking_error_rel}}}};
}

std::string infeasible_detail(const jobs::Prediction& p, double level_db) {
  for (const auto& x : p.quantities) {
    if (x.name != p.limiting) continue;
    return "the table cannot play this reference at level_db " + fmt_num(level_db) +
           ": predicted " + x.name + " " + fmt_num(x.peak) + " " + x.unit + " against its limit " +
           fmt_num(x.limit) + " " + x.unit +
           (std::isfinite(x.margin) ? " (margin " + fmt_num(100.0 * x.margin) + " %)"
                                    : " (" + x.reason + ")") +
           " at t = " + fmt_num(x.at_s) + " s; the largest feasible level is " +
           fmt_num(level_db + p.max_feasible_level_db) + " dB";
  }
  return "the prediction is infeasible";
}

}  // namespace shakelab::api

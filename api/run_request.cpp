#include "api/run_request.hpp"

#include <stdexcept>

#include "api/json_body.hpp"
#include "api/problem.hpp"

namespace shakelab::api {

using nlohmann::json;

const char* to_string(Pace pace) { return pace == Pace::kFast ? "fast" : "realtime"; }

Pace pace_from_string(const std::string& text) {
  if (text == "fast") return Pace::kFast;
  if (text == "realtime") return Pace::kRealtime;
  throw std::invalid_argument("pace '" + text + "': expected fast or realtime");
}

RunRequest parse_run_request(const json& body) {
  if (!body.is_object()) throw validation("/", "the run request must be a JSON object");
  reject_unknown_keys(body, "", {"spec_id", "identification_id", "simulation", "pace", "level_db"});
  RunRequest r;
  r.spec_id = require<std::int64_t>(body, "/spec_id");
  if (r.spec_id < 1) {
    throw validation("/spec_id", "/spec_id = " + std::to_string(r.spec_id) + " must be >= 1");
  }
  r.identification_id = optional<std::int64_t>(body, "/identification_id");
  if (r.identification_id && *r.identification_id < 1) {
    throw validation(
        "/identification_id",
        "/identification_id = " + std::to_string(*r.identification_id) + " must be >= 1");
  }
  if (!absent(body, "/simulation")) r.simulation = parse_simulation(body, "/simulation");
  if (!absent(body, "/pace")) {
    r.pace = pace_from_string(one_of(body, "/pace", {"fast", "realtime"}, "fast"));
  }
  r.level_db = optional<double>(body, "/level_db");
  if (r.level_db && !(*r.level_db >= kMinRunLevelDb && *r.level_db <= kMaxRunLevelDb)) {
    throw validation("/level_db", "/level_db = " + fmt_num(*r.level_db) + " dB is outside [" +
                                      fmt_num(kMinRunLevelDb) + ", " + fmt_num(kMaxRunLevelDb) +
                                      "]");
  }
  return r;
}

json to_json(const RunRequest& r) {
  return {{"spec_id", r.spec_id},
          {"identification_id", r.identification_id ? json(*r.identification_id) : json()},
          {"simulation", r.simulation ? to_json(*r.simulation) : json()},
          {"pace", r.pace ? json(to_string(*r.pace)) : json()},
          {"level_db", r.level_db ? json(*r.level_db) : json()}};
}

}  // namespace shakelab::api

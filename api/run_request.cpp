#include "api/run_request.hpp"

#include <stdexcept>

#include "api/enum_json.hpp"
#include "api/json_body.hpp"
#include "api/problem.hpp"
#include "engine/enum_tables.hpp"

namespace shakelab::api {

using nlohmann::json;

RunRequest parse_run_request(const json& body) {
  if (!body.is_object()) throw validation("/", "the run request must be a JSON object");
  reject_unknown_keys(
      body, "", {"spec_id", "identification_id", "simulation", "pace", "level_db", "pre_runs"});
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
  r.pace = optional_enum<rt::Pacing>(body, "/pace");
  r.level_db = optional<double>(body, "/level_db");
  if (const auto* pr = find(body, "/pre_runs"); pr) {
    if (!pr->is_array())
      throw validation("/pre_runs", "/pre_runs must be an array of {\"level_db\": L}");
    if (pr->size() > kMaxPreRuns) {
      throw validation("/pre_runs", "/pre_runs has " + std::to_string(pr->size()) +
                                        " entries, at most " + std::to_string(kMaxPreRuns));
    }
    for (std::size_t i = 0; i < pr->size(); ++i) {
      const std::string p = join_pointer("/pre_runs", i);
      expect_object(body, p);
      reject_unknown_keys(body, p, {"level_db"});
      const double l = require<double>(body, p + "/level_db");
      if (!(l >= kMinRunLevelDb && l <= kMaxRunLevelDb)) {
        throw validation(p + "/level_db", p + "/level_db = " + fmt_num(l) + " dB is outside [" +
                                              fmt_num(kMinRunLevelDb) + ", " +
                                              fmt_num(kMaxRunLevelDb) + "]");
      }
      r.pre_run_levels_db.push_back(l);
    }
  }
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
          {"pace", r.pace ? json(rt::to_string(*r.pace)) : json()},
          {"level_db", r.level_db ? json(*r.level_db) : json()},
          {"pre_runs", [&] {
             json a = json::array();
             for (double l : r.pre_run_levels_db) a.push_back({{"level_db", l}});
             return a;
           }()}};
}

}  // namespace shakelab::api

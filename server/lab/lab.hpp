#pragma once
/// @file The lab: the one owner of the table, as a thin facade over its parts. Commands
/// (create, start, abort, reset) are checked here and answered at once (201 / 202 / 409); the
/// scheduler queues the jobs and its worker runs them (job_work) and archives them
/// (archive_writer); the telemetry pump carries the loop's samples and events to the hub; the
/// views answer every read.
#include <cstdint>
#include <memory>

#include <nlohmann/json.hpp>

#include "engine/io/link_figures.hpp"
#include "engine/io/plant.hpp"
#include "engine/io/simulation_control.hpp"
#include "engine/rt/loop.hpp"
#include "server/config/config.hpp"
#include "server/http/http_types.hpp"
#include "server/lab/identification_cache.hpp"
#include "server/lab/job_scheduler.hpp"
#include "server/lab/job_work.hpp"
#include "server/lab/prediction.hpp"
#include "server/lab/views.hpp"
#include "server/telemetry/pump.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::telemetry {
class Hub;
}

namespace shakelab::server::lab {

/// The table the composition root (server/app) builds and hands in: the loop that owns the
/// plant, the plant itself, on a simulator only its simulation control, and on a plant with an
/// I/O link its figures.
struct TableParts {
  rt::Loop& loop;
  const io::Plant& plant;
  io::SimulationControl* simulation = nullptr;
  const io::LinkMonitor* link = nullptr;  ///< a plant with an I/O link: its figures
  const char* plant_kind = "simulated";   ///< config plant.kind
};

class Lab {
 public:
  Lab(const Config& cfg, storage::Archive& archive, telemetry::Hub& hub, TableParts table);
  ~Lab();
  /// Starts the loop, the worker and the pump. Returns what real-time privileges the loop got.
  rt::RtPrivileges start();
  void stop();

  // ---- commands (any thread); throw api::ApiError (409 etc.) and change nothing on refusal
  nlohmann::json create_spec(const nlohmann::json& body, const http::Caller& who);
  void delete_spec(std::int64_t id);
  nlohmann::json start_identification(const nlohmann::json& body, const http::Caller& who);
  nlohmann::json approve(std::int64_t id, const http::Caller& who);
  nlohmann::json start_run(const nlohmann::json& body, const http::Caller& who);
  nlohmann::json abort_run(std::int64_t id);
  /// 202: the queued or running identification `id` is stopped safely; 409 when it is neither.
  nlohmann::json abort_identification(std::int64_t id);
  nlohmann::json reset_table();

  [[nodiscard]] const Views& views() const { return views_; }
  [[nodiscard]] const telemetry::Pump& pump() const { return pump_; }
  /// The configuration the lab runs with (limits for reading specs, e.g. the run report).
  [[nodiscard]] const Config& config() const { return cfg_; }
  /// GET /api/v1/specs/{id}/prediction (Predictor::json).
  [[nodiscard]] nlohmann::json prediction(std::int64_t spec_id,
                                          const api::PredictionQuery& q) const {
    return predictor_.json(spec_id, q);
  }
  /// "simulated" | "udp", as configured.
  [[nodiscard]] const char* plant_kind() const { return plant_kind_; }
  /// The telemetry state message of the table now.
  [[nodiscard]] std::string state_message() const;

 private:
  /// 409 when a request carries simulation options and the plant is not a simulator.
  void check_simulation_allowed(bool given) const;
  void broadcast_state();

  Config cfg_;
  storage::Archive& archive_;
  telemetry::Hub& hub_;
  rt::Loop& loop_;
  const io::Plant& plant_;
  io::SimulationControl* simulation_;
  const char* plant_kind_;
  IdentificationCache identifications_;
  JobWork work_;
  JobScheduler scheduler_;
  Views views_;
  Predictor predictor_;
  telemetry::Pump pump_;
};

}  // namespace shakelab::server::lab

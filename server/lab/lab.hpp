#pragma once
/// @file The lab orchestrator: the one owner of the table. It owns the plant, the real-time
/// loop and the job queue of one table; request handlers ask it to start, abort or reset and
/// it answers at once (202 / 409) while a worker thread prepares each job off the loop, hands
/// it in, waits for it and archives the outcome. A pump thread carries telemetry and events
/// from the loop's rings to the hub.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "api/identification_request.hpp"
#include "api/mapping.hpp"
#include "api/spec.hpp"
#include "engine/io/plant.hpp"
#include "engine/io/simulation_control.hpp"
#include "engine/rt/loop.hpp"
#include "server/config/config.hpp"
#include "server/http/http_types.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::telemetry {
class Hub;
}

namespace shakelab::server::lab {

/// Counters for /metrics.
struct LabCounters {
  std::map<std::string, std::uint64_t> jobs_by_state;  ///< "run_completed", ...
};

/// The table the composition root (server/app) builds and hands in: the loop that owns the
/// plant, the plant itself (for its kind) and, on a simulator only, its simulation control.
struct TableParts {
  rt::Loop& loop;
  const io::Plant& plant;
  io::SimulationControl* simulation = nullptr;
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
  nlohmann::json reset_table();

  // ---- views
  nlohmann::json table_json() const;
  nlohmann::json spec_json(std::int64_t id) const;
  nlohmann::json specs_json(const api::Pagination& page) const;
  nlohmann::json identification_json(std::int64_t id) const;
  nlohmann::json identifications_json(const api::Pagination& page) const;
  nlohmann::json frf_json(std::int64_t id, int decimate) const;
  nlohmann::json run_json(std::int64_t id) const;
  nlohmann::json runs_json(const api::Pagination& page, std::optional<std::int64_t> spec_id) const;
  /// Archived signals of a finished run (409 otherwise).
  api::SignalSet run_signals(std::int64_t id, const std::vector<std::string>& names) const;

  /// Prometheus lines of the lab and the loop.
  std::string metrics_text() const;
  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] const rt::Loop& loop() const { return *loop_; }
  /// "simulated" | "hardware", from the plant.
  [[nodiscard]] const char* plant_kind() const { return io::to_string(plant_.kind()); }
  /// Current table state name: idle | identifying | running | fault.
  std::string state_name() const;
  std::optional<api::JobRef> current_job() const;

 private:
  struct Pending {
    std::string type;  ///< identification | run
    std::int64_t id = 0;
  };
  struct ActiveJob;

  void worker_main();
  void pump_main();
  void run_identification(std::int64_t id);
  void run_test(std::int64_t id);
  /// Hands a job to the loop and waits for it to come back. Returns nullptr when the loop
  /// refused it.
  std::unique_ptr<rt::Job> execute(std::unique_ptr<rt::Job> job);
  std::shared_ptr<const sysid::IdentificationResult> load_identification(std::int64_t id) const;
  api::SpecDocument load_spec(std::int64_t id) const;
  void broadcast_state();
  void record_fault(const rt::Job& job);
  void count_job(const std::string& type, const std::string& status);
  api::SpecLimits spec_limits() const;
  rt::InterlockLimits interlock_limits() const;
  void check_table_free_locked() const;
  /// 409 when a request carries simulation options and the plant is not a simulator.
  void check_simulation_allowed(bool given) const;
  std::function<void(io::Plant&)> job_setup(const std::optional<api::SimulationOptions>& s) const;
  /// 0..1 for the current job `id`, never decreasing while it runs.
  double progress_of(std::int64_t id) const;

  Config cfg_;
  storage::Archive& archive_;
  telemetry::Hub& hub_;
  rt::Loop* loop_;
  const io::Plant& plant_;
  io::SimulationControl* simulation_;

  mutable std::mutex
      mu_;  // guards the fields below; never held across the loop or the archive's long writes
  std::condition_variable cv_;
  std::deque<Pending> queue_;
  std::optional<Pending> current_;
  bool abort_requested_ = false;
  bool stopping_ = false;
  std::optional<api::FaultView> fault_;
  // Progress of the current job across its loop passes (classical iterations): the fraction
  // done before the pass now on the loop, and the share of the whole each pass takes.
  double progress_base_ = 0.0;
  double progress_span_ = 1.0;
  mutable std::map<std::int64_t, std::shared_ptr<const sysid::IdentificationResult>> ident_cache_;
  LabCounters counters_;

  std::atomic<bool> pump_stop_{false};
  std::thread worker_;
  std::thread pump_;
};

}  // namespace shakelab::server::lab

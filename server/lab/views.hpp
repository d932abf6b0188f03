#pragma once
/// @file The read side of the lab: every GET's JSON, built from the archive, the scheduler's
/// status and the loop's figures. Any thread; reads only.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/mapping.hpp"
#include "engine/io/link_figures.hpp"
#include "engine/rt/loop.hpp"
#include "server/lab/identification_cache.hpp"
#include "server/lab/job_scheduler.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

class Views {
 public:
  struct Sources {
    storage::Archive& archive;
    const JobScheduler& scheduler;
    const rt::Loop& loop;
    const IdentificationCache& identifications;
    std::string plant_kind;               ///< "simulated" | "udp"
    rt::Pacing pace = rt::Pacing::kFast;  ///< the server's configured pace
    double dt_s = 1e-4;
    const io::LinkMonitor* link = nullptr;  ///< a plant with an I/O link: loop.io, shakelab_io_*
  };
  explicit Views(Sources s) : s_(std::move(s)) {}

  [[nodiscard]] nlohmann::json table() const;
  [[nodiscard]] nlohmann::json spec(std::int64_t id) const;
  /// `table`: "" this server's table, "*" all tables, or a table's name.
  [[nodiscard]] nlohmann::json specs(const api::Pagination& page,
                                     const storage::TableSelector& table = {}) const;
  [[nodiscard]] nlohmann::json identification(std::int64_t id) const;
  [[nodiscard]] nlohmann::json identifications(const api::Pagination& page,
                                               const storage::TableSelector& table = {}) const;
  [[nodiscard]] nlohmann::json frf(std::int64_t id, int decimate) const;
  [[nodiscard]] nlohmann::json run(std::int64_t id) const;
  [[nodiscard]] nlohmann::json runs(const api::Pagination& page,
                                    std::optional<std::int64_t> spec_id,
                                    const storage::TableSelector& table = {}) const;
  /// Archived signals of a finished run (409 while it is queued or running, 410 once
  /// retention deleted them).
  [[nodiscard]] api::SignalSet run_signals(std::int64_t id,
                                           const std::vector<std::string>& names) const;
  /// The table's current job for telemetry messages.
  [[nodiscard]] std::optional<api::JobRef> current_job() const;
  /// Prometheus lines of the table and the loop.
  [[nodiscard]] std::string metrics_text() const;

 private:
  Sources s_;
};

}  // namespace shakelab::server::lab

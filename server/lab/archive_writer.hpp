#pragma once
/// @file How the outcome of a job is written to the archive: status transitions, results and
/// the layout of a run's archived signals. One write per outcome (storage commits a run's result
/// and signals in one transaction). Worker thread; never called with a scheduler lock held.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/io/link_figures.hpp"
#include "engine/rt/job.hpp"
#include "engine/sysid/identification_result.hpp"
#include "storage/archive.hpp"

namespace shakelab::server::lab {

class ArchiveWriter {
 public:
  /// `link`: the I/O link of a hardware plant, for the detail of an io abort (may be null).
  explicit ArchiveWriter(storage::Archive& archive, const io::LinkMonitor* link = nullptr)
      : archive_(archive), link_(link) {}

  void identification_running(std::int64_t id);
  void identification_completed(std::int64_t id, const sysid::IdentificationResult& result);
  /// Ended without a result: `status` aborted (an operator), interrupted (the server's
  /// shutdown) or failed (anything else), with `why`.
  void identification_ended(std::int64_t id, const std::string& why,
                            storage::IdentificationStatus status);

  void run_running(std::int64_t id);
  /// An abort that came before the run reached the loop: aborted at 0 s, no signals.
  void run_aborted_before_start(std::int64_t id);
  /// The run's last pass (its recording is moved out into the archived signals) and metrics.
  /// Returns the archive status written. `interrupted`: an abort the server's shutdown sent,
  /// archived as interrupted with abort_reason "shutdown".
  storage::RunStatus run_finished(std::int64_t id, rt::Job& last_pass,
                                  const nlohmann::json& metrics, double dt_s,
                                  bool interrupted = false);
  /// `interrupted`: archived interrupted (the server's shutdown), not failed.
  void run_failed(std::int64_t id, const std::string& why, bool interrupted = false);
  /// How a run that was never played ends.
  enum class Unplayed { kFailed, kAborted, kInterrupted };
  /// A run that was never played because a pre-run before it did not complete: failed, aborted
  /// (an operator abort) or interrupted (the server's shutdown), with `why` and the metrics
  /// gathered so far; no signals.
  void run_unplayed(std::int64_t id, Unplayed end, const std::string& why,
                    const nlohmann::json& metrics);

 private:
  storage::Archive& archive_;
  const io::LinkMonitor* link_;
};

}  // namespace shakelab::server::lab

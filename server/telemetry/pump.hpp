#pragma once
/// @file The telemetry pump: one thread that drains the loop's outgoing rings (samples and
/// events) into the hub and turns events into messages. The loop never signals per sample (a
/// wake-up per cycle would cost the cycle), so the pump drains at a steady short period when
/// the rings are empty; it never touches the loop otherwise.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/mapping.hpp"
#include "engine/rt/loop.hpp"
#include "server/telemetry/hub.hpp"

namespace shakelab::server::telemetry {

class Pump {
 public:
  /// The job the loop is running, for the frames' and events' "job" (the loop knows only ids).
  using CurrentJob = std::function<std::optional<api::JobRef>()>;
  /// Called when the loop's state changes (the table's state message follows from it).
  using StateChanged = std::function<void()>;
  /// The detail text of an interlock trip (the lab adds what a hardware link saw).
  using TripDetail = std::function<std::string(const rt::Trip&)>;

  Pump(rt::Loop& loop, Hub& hub, CurrentJob current_job, StateChanged state_changed,
       TripDetail trip_detail = api::trip_detail);
  ~Pump();  ///< stop()
  Pump(const Pump&) = delete;
  Pump& operator=(const Pump&) = delete;

  void start();
  /// Broadcast the table's state after the loop's events already emitted (thread-safe; the
  /// scheduler calls it when a job is admitted, finishing or gone).
  void request_state() noexcept { state_asked_.store(true, std::memory_order_release); }
  /// Drains what is left once more, then joins the thread. Idempotent.
  void stop();

 private:
  void main();
  bool drain_samples();
  bool drain_events();

  rt::Loop& loop_;
  Hub& hub_;
  CurrentJob current_job_;
  StateChanged state_changed_;
  TripDetail trip_detail_;
  std::vector<rt::TelemetrySample> buf_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> state_asked_{false};
  std::thread thread_;
};

}  // namespace shakelab::server::telemetry

#pragma once
/// @file The telemetry pump: one thread that drains the loop's outgoing rings (samples and
/// events) into the hub and turns events into messages.
///
/// The loop thread never signals the pump: a futex wake is a system call in the 10 kHz cycle,
/// and per sample it would cost more than the cycle's own work. So while the loop can produce
/// (a job is queued or on the loop, or the loop cycles at idle in realtime pacing) the pump
/// drains the rings every kDrainPeriod, a batching period: every wake then finds samples. When
/// the loop cannot produce (fast pacing, no job: the loop itself sleeps until a command) the
/// pump blocks on an atomic until a non-real-time thread calls request_state() or stop(): no
/// polling at rest. Every job and every reset reaches the loop through the scheduler, which
/// calls request_state() when a job is queued, started, finishing or gone and when a fault is
/// cleared; after a wake the pump drains for kLinger more before it rests again, so that what
/// the loop emits in answer to a command sent just after the wake (a reset's fault_cleared)
/// still goes out at once.
#include <atomic>
#include <chrono>
#include <cstdint>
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
  /// Broadcast the table's state after the loop's events already emitted, waking the pump if it
  /// rests (thread-safe, not for the loop thread: it may be a futex wake; the scheduler calls it
  /// when a job is queued, started, finishing or gone, and when a fault is cleared).
  void request_state() noexcept;
  /// The drain period while the loop can produce: 2 ms is 20 loop cycles, far below a 40 ms
  /// frame, and 1/1600 of the 3.3 s the telemetry ring holds at 10 kHz.
  static constexpr std::chrono::milliseconds kDrainPeriod{2};
  /// How long the pump keeps draining after a wake or the last sample or event before it rests.
  static constexpr std::chrono::milliseconds kLinger{250};
  /// Times the pump has blocked at rest (tests: an idle loop is not polled).
  [[nodiscard]] std::uint64_t rests() const noexcept {
    return rests_.load(std::memory_order_relaxed);
  }
  /// Drains what is left once more, then joins the thread. Idempotent.
  void stop();

 private:
  void main();
  bool drain_samples();
  bool drain_events();
  [[nodiscard]] bool loop_may_produce() const;
  void wake() noexcept;

  rt::Loop& loop_;
  Hub& hub_;
  CurrentJob current_job_;
  StateChanged state_changed_;
  TripDetail trip_detail_;
  std::vector<rt::TelemetrySample> buf_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> state_asked_{false};
  std::atomic<std::uint32_t> wake_{0};  // bumped by request_state() and stop()
  std::atomic<std::uint64_t> rests_{0};
  std::thread thread_;
};

}  // namespace shakelab::server::telemetry

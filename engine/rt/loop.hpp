#pragma once
/// @file The real-time loop: one thread owns the Plant and executes jobs one cycle per
/// control period, talking to the rest of the service only through lock-free handoffs:
/// the command mailbox in; telemetry samples, events and finished jobs out; atomics for
/// state and counters. The cycle itself is rt::JobRunner, shared with run_blocking().
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "engine/io/plant.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/job_runner.hpp"
#include "engine/rt/loop_stats.hpp"
#include "engine/rt/mailbox.hpp"
#include "engine/rt/pacing.hpp"
#include "engine/rt/spsc_ring.hpp"
#include "engine/rt/telemetry.hpp"

namespace shakelab::rt {

/// idle | running | fading (a job in its planned stop / centering) | fault (after an interlock
/// trip, until a reset command). An operator abort goes running -> fading -> idle.
enum class LoopState : std::uint8_t { kIdle, kRunning, kFading, kFault };
[[nodiscard]] const char* to_string(LoopState s) noexcept;

struct LoopConfig {
  Pacing pacing = Pacing::kFast;  ///< default for jobs without their own
  double spin_s = 20e-6;          ///< realtime: busy-wait this long before each deadline
  /// SCHED_FIFO priority requested in start() when `pacing` is kRealtime (a fast-paced loop
  /// never asks: its jobs run flat out); 0: never.
  int sched_priority = 80;
  bool lock_memory = true;                 ///< mlockall(MCL_CURRENT | MCL_FUTURE) in start()
  std::size_t telemetry_capacity = 16384;  ///< >= 1 s at 10 kHz
  std::size_t event_capacity = 1024;
  std::size_t command_capacity = 64;
  std::size_t return_capacity = 64;
  std::size_t max_rms_window_samples = 100000;  ///< longest RMS window a job may ask (10 s)
  /// Realtime pacing keeps cycling while idle (a table must be held, and monitors see it):
  /// the stop's valve law holds it at rest at centre when idle, the valve is held at null in
  /// fault.
  bool idle_hold = true;
  IdleHold idle;               ///< law, plant model and valve limit of the idle hold
  bool idle_telemetry = true;  ///< publish samples (job id 0) while idle in realtime
};

/// What start() obtained; the server logs a warning for anything not granted.
struct RtPrivileges {
  bool sched_fifo = false;
  int sched_errno = 0;  ///< errno of pthread_setschedparam when refused (EPERM: no CAP_SYS_NICE)
  bool memory_locked = false;
  int mlock_errno = 0;
};

class Loop {
 public:
  /// Allocates every ring and buffer; the plant must outlive the loop and is touched only by
  /// the loop thread between start() and stop(). Not RT-safe.
  Loop(io::Plant& plant, const LoopConfig& config);
  ~Loop();  ///< stop(), then frees any job still held
  Loop(const Loop&) = delete;
  Loop& operator=(const Loop&) = delete;

  /// Spawns the loop thread; requests SCHED_FIFO and mlockall as configured and reports what
  /// was granted (the loop never logs). Calling it twice returns the first result.
  RtPrivileges start();
  /// Aborts and settles the active job, returns queued jobs, joins the thread. Idempotent.
  void stop();
  [[nodiscard]] bool running() const noexcept { return thread_.joinable(); }

  // --- Commands (any thread; serialised by a producer-side mutex the loop never takes) ---
  /// Hands a prepared job to the loop. On success `job` is released (the loop owns it until
  /// it comes back from take_finished()); false when the mailbox is full (job untouched).
  bool submit(std::unique_ptr<Job>& job);
  bool abort();
  bool reset_fault();

  // --- Outputs (one consumer thread each) ---
  /// A job the loop is done with (completed, aborted, failed or refused), or null.
  [[nodiscard]] std::unique_ptr<Job> take_finished();
  /// How many jobs the loop has put in the return ring so far. With wait_for_return() an
  /// owner sleeps until a job comes back instead of polling take_finished(): read returns(),
  /// try take_finished(), and if it is empty wait_for_return(that count).
  [[nodiscard]] std::uint32_t returns() const noexcept {
    return returns_.load(std::memory_order_acquire);
  }
  /// Blocks (off-loop threads only) until returns() differs from `seen`. The loop wakes the
  /// waiter once per returned job (one futex wake when someone waits; never per cycle).
  void wait_for_return(std::uint32_t seen) const noexcept {
    returns_.wait(seen, std::memory_order_acquire);
  }
  [[nodiscard]] SpscRing<TelemetrySample>& telemetry() noexcept { return telemetry_; }
  [[nodiscard]] SpscRing<LoopEvent>& events() noexcept { return events_; }

  // --- Atomics readable from anywhere ---
  [[nodiscard]] LoopState state() const noexcept { return state_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint64_t current_job_id() const noexcept {
    return job_id_.load(std::memory_order_acquire);
  }
  [[nodiscard]] double progress() const noexcept {
    return progress_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] double plant_time_s() const noexcept {
    return plant_t_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t telemetry_dropped() const noexcept {
    return telemetry_dropped_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t events_dropped() const noexcept {
    return events_dropped_.load(std::memory_order_relaxed);
  }
  /// Jobs the loop had to delete itself because the return ring stayed full (should be 0).
  [[nodiscard]] std::uint64_t jobs_freed_on_loop() const noexcept {
    return freed_on_loop_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] const LoopStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const LoopConfig& config() const noexcept { return config_; }

 private:
  bool send(const Command& c);
  void thread_main() noexcept;
  void handle_idle_command(const Command& c) noexcept;
  void handle_busy_command(const Command& c) noexcept;
  void start_job(Job* job) noexcept;
  void finish_job() noexcept;
  void give_back(Job* job) noexcept;
  void flush_returns() noexcept;
  void notify_return() noexcept;
  void emit(const LoopEvent& e) noexcept;
  void run_cycle(Pacing pacing) noexcept;

  io::Plant& plant_;
  LoopConfig config_;
  Mailbox mailbox_;
  SpscRing<TelemetrySample> telemetry_;
  SpscRing<LoopEvent> events_;
  JobRunner runner_;
  LoopStats stats_;
  Pacer pacer_;
  std::thread thread_;
  std::mutex producer_mutex_;  // off-loop only: lets several server threads send commands
  std::mutex consumer_mutex_;  // off-loop only: take_finished from several threads
  RtPrivileges privileges_{};
  bool stop_requested_ = false;  // loop thread only
  bool paced_ = false;           // loop thread only: deadlines valid
  static constexpr std::size_t kMaxPendingReturns = 8;
  Job* pending_returns_[kMaxPendingReturns] = {};
  std::size_t pending_count_ = 0;

  std::atomic<LoopState> state_{LoopState::kIdle};
  std::atomic<std::uint64_t> job_id_{0};
  std::atomic<double> progress_{0.0};
  std::atomic<double> plant_t_{0.0};
  std::atomic<std::uint64_t> telemetry_dropped_{0};
  std::atomic<std::uint64_t> events_dropped_{0};
  std::atomic<std::uint64_t> freed_on_loop_{0};
  std::atomic<std::uint32_t> returns_{0};
};

/// Executes a whole job in the caller's thread with the loop's cycle code (JobRunner) and
/// pacing (job.pacing or config.pacing); `abort`, when given, is polled every cycle;
/// `stats`, when given, receives the cycle figures. Runs job.on_start first. The job must be
/// prepared; its recording is trimmed on return. Returns the job's status.
JobStatus run_blocking(io::Plant& plant, Job& job, const LoopConfig& config,
                       const std::atomic<bool>* abort = nullptr, LoopStats* stats = nullptr);

}  // namespace shakelab::rt

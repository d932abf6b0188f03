#pragma once
/// @file The loop's timing policy, kept apart from the cycle: realtime pacing waits for
/// absolute 100 us deadlines on CLOCK_MONOTONIC; fast pacing does not wait at all.
#include <cstdint>
#include <ctime>

namespace shakelab::rt {

enum class Pacing : std::uint8_t {
  kFast,      ///< no waiting: simulated time only (tests, campaigns); simulated plant only
  kRealtime,  ///< one cycle per control period of wall-clock time
};

[[nodiscard]] const char* to_string(Pacing p) noexcept;

/// Absolute-deadline pacer. wait() sleeps with clock_nanosleep(CLOCK_MONOTONIC,
/// TIMER_ABSTIME) until `spin_s` before the deadline, then spins on clock_gettime to it,
/// which removes most of the scheduler's wake-up jitter at the cost of a few microseconds of
/// CPU per cycle. end_cycle() moves the deadline on by one period and reports an overrun
/// when the cycle finished after the next deadline; when the loop has fallen more than one
/// whole period behind, the deadlines are re-based on now (no burst of catch-up cycles: a
/// plant must not see time compressed). RT-safe; single thread.
class Pacer {
 public:
  Pacer(double period_s, double spin_s) noexcept;
  /// Next deadline = now + one period.
  void resync() noexcept;
  /// Waits for the current deadline; returns the lateness of the wake-up in seconds (>= 0).
  double wait() noexcept;
  /// Call after the cycle's work; returns true when it overran the next deadline.
  bool end_cycle() noexcept;
  /// Consecutive overruns up to the last end_cycle().
  [[nodiscard]] int overrun_streak() const noexcept { return streak_; }
  /// Monotonic clock in nanoseconds.
  [[nodiscard]] static std::int64_t now_ns() noexcept;

 private:
  std::int64_t period_ns_;
  std::int64_t spin_ns_;
  std::int64_t deadline_ns_ = 0;
  int streak_ = 0;
};

}  // namespace shakelab::rt

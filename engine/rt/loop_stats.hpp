#pragma once
/// @file Figures of the loop's timing: cycle compute time and wake-up lateness histograms,
/// overruns and the longest overrun burst. One writer (the loop thread), any number of
/// readers on other threads, no locks: every bucket and counter is a relaxed atomic, so a
/// reader sees each one whole though not all from the same instant (a snapshot taken during a
/// run can be off by the few cycles recorded while it was read).
#include <array>
#include <atomic>
#include <cstdint>

namespace shakelab::rt {

/// Percentiles of one histogram, in seconds.
struct LatencySummary {
  std::uint64_t count = 0;
  double p50_s = 0.0;
  double p99_s = 0.0;
  double p999_s = 0.0;
  double max_s = 0.0;  ///< exact, not bucketed
};

/// Log-spaced histogram of durations: kBucketsPerDecade buckets per decade from 10 ns to
/// 10 s, plus an underflow and an overflow bucket. A percentile is interpolated
/// geometrically inside its bucket and capped at the exact maximum, so its relative error is
/// below one bucket width, 10^(1/kBucketsPerDecade) - 1 = 7.5 %.
class LatencyHistogram {
 public:
  static constexpr int kBucketsPerDecade = 32;
  static constexpr int kDecades = 9;  // 1e-8 s .. 1e1 s
  static constexpr double kMinSeconds = 1e-8;
  static constexpr int kBuckets = kBucketsPerDecade * kDecades + 2;

  /// Writer side. RT-safe (a log10 and two relaxed stores).
  void record(double seconds) noexcept;
  /// Reader side: nearest-rank percentile q in [0, 1] (0 with no samples).
  [[nodiscard]] double percentile(double q) const noexcept;
  [[nodiscard]] LatencySummary summary() const noexcept;
  [[nodiscard]] std::uint64_t count() const noexcept;
  /// Lower edge in seconds of bucket i (i = 1..kBuckets-1; bucket 0 is [0, kMinSeconds)).
  [[nodiscard]] static double bucket_lower_s(int i) noexcept;

 private:
  std::array<std::atomic<std::uint64_t>, kBuckets> buckets_{};
  std::atomic<double> max_s_{0.0};
};

/// Everything the server publishes about the loop (GET /api/v1/table, /metrics).
struct LoopStatsSnapshot {
  std::uint64_t cycles = 0;                 ///< cycles executed (jobs and realtime idle)
  std::uint64_t paced_cycles = 0;           ///< of which under realtime pacing
  std::uint64_t overruns = 0;               ///< cycles finished after the next deadline
  std::uint64_t longest_overrun_burst = 0;  ///< most consecutive overruns
  LatencySummary compute;                   ///< read -> ... -> advance, every cycle
  LatencySummary lateness;                  ///< wake-up minus deadline, realtime pacing only
};

class LoopStats {
 public:
  /// Writer: one cycle. lateness_s < 0 means "not paced" (fast pacing). RT-safe.
  void record_cycle(double compute_s, double lateness_s, bool overrun) noexcept;
  [[nodiscard]] LoopStatsSnapshot snapshot() const noexcept;
  [[nodiscard]] const LatencyHistogram& compute() const noexcept { return compute_; }
  [[nodiscard]] const LatencyHistogram& lateness() const noexcept { return lateness_; }

 private:
  LatencyHistogram compute_;
  LatencyHistogram lateness_;
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> paced_cycles_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> longest_burst_{0};
  std::uint64_t burst_ = 0;  // writer-only
};

}  // namespace shakelab::rt

#include "engine/rt/loop_stats.hpp"

#include <algorithm>
#include <cmath>

namespace shakelab::rt {

namespace {
// Single writer: a relaxed load + store is enough and cheaper than a read-modify-write.
inline void bump(std::atomic<std::uint64_t>& c) noexcept {
  c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}
}  // namespace

double LatencyHistogram::bucket_lower_s(int i) noexcept {
  if (i <= 0) return 0.0;
  return kMinSeconds * std::pow(10.0, static_cast<double>(i - 1) / kBucketsPerDecade);
}

void LatencyHistogram::record(double seconds) noexcept {
  if (!(seconds >= 0.0)) seconds = 0.0;  // also maps NaN to 0
  int i = 0;
  if (seconds >= kMinSeconds) {
    i = 1 + static_cast<int>(std::floor(std::log10(seconds / kMinSeconds) * kBucketsPerDecade));
    i = std::clamp(i, 1, kBuckets - 1);
  }
  bump(buckets_[i]);
  if (seconds > max_s_.load(std::memory_order_relaxed)) {
    max_s_.store(seconds, std::memory_order_relaxed);
  }
}

std::uint64_t LatencyHistogram::count() const noexcept {
  std::uint64_t n = 0;
  for (const auto& b : buckets_) n += b.load(std::memory_order_relaxed);
  return n;
}

double LatencyHistogram::percentile(double q) const noexcept {
  std::array<std::uint64_t, kBuckets> c{};
  std::uint64_t n = 0;
  for (int i = 0; i < kBuckets; ++i) n += (c[i] = buckets_[i].load(std::memory_order_relaxed));
  if (n == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // Nearest rank: the smallest sample with at least q*n samples at or below it.
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * n)));
  const double max_s = max_s_.load(std::memory_order_relaxed);
  std::uint64_t below = 0;
  for (int i = 0; i < kBuckets; ++i) {
    if (below + c[i] >= rank) {
      if (i == 0) return std::min(kMinSeconds, max_s);
      if (i == kBuckets - 1) return max_s;  // overflow: nothing better than the maximum
      const double lo = bucket_lower_s(i);
      const double hi = bucket_lower_s(i + 1);
      // Rank position inside the bucket, at the centre of its sample's share.
      const double frac = (static_cast<double>(rank - below) - 0.5) / static_cast<double>(c[i]);
      return std::min(lo * std::pow(hi / lo, frac), max_s);
    }
    below += c[i];
  }
  return max_s;
}

LatencySummary LatencyHistogram::summary() const noexcept {
  LatencySummary s;
  s.count = count();
  s.p50_s = percentile(0.50);
  s.p99_s = percentile(0.99);
  s.p999_s = percentile(0.999);
  s.max_s = max_s_.load(std::memory_order_relaxed);
  return s;
}

void LoopStats::record_cycle(double compute_s, double lateness_s, bool overrun) noexcept {
  bump(cycles_);
  compute_.record(compute_s);
  if (lateness_s >= 0.0) {
    bump(paced_cycles_);
    lateness_.record(lateness_s);
  }
  if (overrun) {
    bump(overruns_);
    ++burst_;
    if (burst_ > longest_burst_.load(std::memory_order_relaxed)) {
      longest_burst_.store(burst_, std::memory_order_relaxed);
    }
  } else {
    burst_ = 0;
  }
}

LoopStatsSnapshot LoopStats::snapshot() const noexcept {
  LoopStatsSnapshot s;
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.paced_cycles = paced_cycles_.load(std::memory_order_relaxed);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.longest_overrun_burst = longest_burst_.load(std::memory_order_relaxed);
  s.compute = compute_.summary();
  s.lateness = lateness_.summary();
  return s;
}

}  // namespace shakelab::rt

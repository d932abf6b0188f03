#pragma once
/// @file Fixed-capacity lock-free single-producer/single-consumer ring: the only queue that
/// crosses the real-time boundary. One thread pushes, one thread pops; both sides are
/// wait-free, noexcept and allocation-free after construction.
#include <atomic>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace shakelab::rt {

/// Cache-line size used to keep the producer's and consumer's indices apart (false sharing
/// between the loop core and the consumer core would cost a coherence miss per cycle).
inline constexpr std::size_t kCacheLine = 64;

/// Bounded SPSC ring of trivially copyable values (the loop's samples, events and commands).
///
/// Indices grow monotonically and are masked into the power-of-two buffer; the producer
/// publishes with a release store of `head_`, the consumer with a release store of `tail_`,
/// and each side caches the other's index so that the common case touches only its own
/// cache line. Exactly one producer thread and one consumer thread at a time.
template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds plain values");
  static_assert(std::is_default_constructible_v<T>, "SpscRing preallocates its slots");

 public:
  /// Allocates room for at least `min_capacity` elements (rounded up to a power of two).
  /// Not real-time safe. Throws std::invalid_argument for 0 or absurd sizes.
  explicit SpscRing(std::size_t min_capacity) {
    if (min_capacity == 0 || min_capacity > (std::size_t{1} << 30)) {
      throw std::invalid_argument("SpscRing: capacity must be in [1, 2^30], got " +
                                  std::to_string(min_capacity));
    }
    std::size_t cap = 1;
    while (cap < min_capacity) cap <<= 1;
    capacity_ = cap;
    mask_ = cap - 1;
    slots_ = std::make_unique<T[]>(cap);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer: appends `value`; false (and nothing written) when the ring is full. RT-safe.
  bool try_push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ == capacity_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ == capacity_) return false;
    }
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: removes the oldest element into `out`; false when empty. RT-safe.
  bool try_pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) return false;
    }
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: removes up to `max` elements into `out[0..n)` in order; returns n. One
  /// acquire and one release for the whole batch. RT-safe.
  std::size_t pop_bulk(T* out, std::size_t max) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    cached_head_ = head_.load(std::memory_order_acquire);
    std::size_t n = cached_head_ - tail;
    if (n > max) n = max;
    for (std::size_t i = 0; i < n; ++i) out[i] = slots_[(tail + i) & mask_];
    tail_.store(tail + n, std::memory_order_release);
    return n;
  }

  /// Elements currently queued, as seen from any thread (approximate while both run).
  [[nodiscard]] std::size_t size_approx() const noexcept {
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t head = head_.load(std::memory_order_acquire);
    return head - tail;
  }
  [[nodiscard]] bool empty_approx() const noexcept { return size_approx() == 0; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

 private:
  // Producer's line: its index and its cached copy of the consumer's.
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t cached_tail_ = 0;
  // Consumer's line.
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t cached_head_ = 0;
  // Read-only after construction.
  alignas(kCacheLine) std::size_t capacity_ = 0;
  std::size_t mask_ = 0;
  std::unique_ptr<T[]> slots_;
};

}  // namespace shakelab::rt

#pragma once
/// @file Block-parallel post-processing on two cores with the serial loop's results, bit for
/// bit: the per-block work that is independent of the other blocks (copies, FFTs, filters) runs
/// on two lanes, and whatever combines blocks (sums of spectra, normal equations) runs on the
/// calling thread in block order, exactly as the serial loop did. Off-line code only (it starts
/// a thread per pair of blocks); not RT-safe.
#include <future>

namespace shakelab::sysid {

/// The calling thread runs every block itself while a SerialBlocks lives on it: the serial code
/// the two lanes replace (same calls in the same order, so the same results bit for bit), for
/// benchmarks' baselines and for the test that holds the two to the same bits.
class SerialBlocks {
 public:
  SerialBlocks() noexcept : was_(active()) { active() = true; }
  ~SerialBlocks() { active() = was_; }
  SerialBlocks(const SerialBlocks&) = delete;
  SerialBlocks& operator=(const SerialBlocks&) = delete;
  [[nodiscard]] static bool& active() noexcept {
    thread_local bool serial = false;
    return serial;
  }

 private:
  bool was_;
};

/// For b = 0..blocks-1: prepare(b, lane) with lane = b % 2 (each lane owns its own buffers and
/// FFT plan, so the two lanes share nothing writable), then consume(b, lane) in block order on
/// the calling thread. prepare(b + 1, 1) runs on a second thread while the caller runs
/// prepare(b, 0) and consume(b, 0). An exception from either lane reaches the caller after both
/// lanes have stopped. If no thread can be started the pair runs serially (same results).
template <class Prepare, class Consume>
void for_each_block_two_lanes(int blocks, Prepare&& prepare, Consume&& consume) {
  if (SerialBlocks::active()) {
    for (int b = 0; b < blocks; ++b) {
      prepare(b, b % 2);
      consume(b, b % 2);
    }
    return;
  }
  for (int b = 0; b < blocks; b += 2) {
    const bool pair = b + 1 < blocks;
    std::future<void> odd;
    if (pair) {
      odd = std::async(std::launch::async | std::launch::deferred,
                       [&prepare, b] { prepare(b + 1, 1); });
    }
    prepare(b, 0);
    consume(b, 0);
    if (pair) {
      odd.get();
      consume(b + 1, 1);
    }
  }
}

}  // namespace shakelab::sysid

#pragma once
/// @file Commands into the loop and finished jobs out of it. A command is a small POD carried
/// by an SPSC ring; a start command hands a prepared Job over by pointer (ownership moves to
/// the loop), and the loop gives every job back through the return ring so that its buffers
/// are freed off the loop.
#include <atomic>
#include <cstdint>

#include "engine/rt/job.hpp"
#include "engine/rt/spsc_ring.hpp"

namespace shakelab::rt {

enum class CommandType : std::uint8_t {
  kStartJob,    ///< job: owned by the loop from here on
  kAbort,       ///< abort the active job through the planned stop (returns to idle)
  kResetFault,  ///< clear a fault left by an interlock trip
  kStop,        ///< end the loop thread (abort and settle the active job first)
};

struct Command {
  CommandType type = CommandType::kAbort;
  Job* job = nullptr;  ///< kStartJob only
};

/// The two rings plus a wake-up counter for a loop that sleeps while idle in fast pacing.
/// Producer of `commands` and consumer of `finished`: the owner's thread; the other ends: the
/// loop thread.
struct Mailbox {
  explicit Mailbox(std::size_t command_capacity = 64, std::size_t return_capacity = 64)
      : commands(command_capacity), finished(return_capacity) {}
  SpscRing<Command> commands;
  SpscRing<Job*> finished;
  /// Bumped and notified after each push into `commands`; the idle loop waits on it.
  std::atomic<std::uint32_t> wake{0};

  void notify() noexcept {
    wake.fetch_add(1, std::memory_order_release);
    wake.notify_one();
  }
};

}  // namespace shakelab::rt

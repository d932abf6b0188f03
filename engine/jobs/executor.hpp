#pragma once
/// @file Where a plan's passes execute. A plan (plan.hpp) builds each pass's prepared rt::Job
/// and hands it to an Executor, which returns it finished. The service submits to its running
/// loop (LoopExecutor); `shakelab reproduce` and tests run it in their own thread with the same
/// cycle code (BlockingExecutor). Both run rt::JobRunner, so a plan's outcome does not depend
/// on where it ran. Not RT code (executors allocate nothing, but block).
#include <cstdint>
#include <functional>
#include <memory>

#include "engine/io/plant.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/loop.hpp"

namespace shakelab::jobs {

class Executor {
 public:
  virtual ~Executor() = default;
  /// Executes a prepared job to its end and returns it with its status (completed, aborted,
  /// failed, or refused when it could not start) and its recording trimmed. Throws
  /// std::runtime_error when the job could not be handed over at all.
  virtual std::unique_ptr<rt::Job> execute(std::unique_ptr<rt::Job> job) = 0;
};

/// rt::run_blocking in the caller's thread: `shakelab reproduce`, tests, benchmarks.
class BlockingExecutor final : public Executor {
 public:
  /// `abort`, when given, is polled every cycle (rt::run_blocking).
  BlockingExecutor(io::Plant& plant, rt::LoopConfig config,
                   const std::atomic<bool>* abort = nullptr);
  std::unique_ptr<rt::Job> execute(std::unique_ptr<rt::Job> job) override;

 private:
  io::Plant& plant_;
  rt::LoopConfig config_;
  const std::atomic<bool>* abort_;
};

/// Submits to a running rt::Loop and sleeps until the loop hands the job back
/// (Loop::wait_for_return: no polling). The owner must be the loop's only submitter.
class LoopExecutor final : public Executor {
 public:
  /// `abort_requested` is asked once right after each submit: an abort that arrived while the
  /// job was being prepared (and so found the loop idle) is sent again, now behind the start.
  explicit LoopExecutor(rt::Loop& loop, std::function<bool()> abort_requested = {});
  std::unique_ptr<rt::Job> execute(std::unique_ptr<rt::Job> job) override;

 private:
  rt::Loop& loop_;
  std::function<bool()> abort_requested_;
};

}  // namespace shakelab::jobs

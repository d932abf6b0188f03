#include "engine/jobs/executor.hpp"

#include <stdexcept>

namespace shakelab::jobs {

BlockingExecutor::BlockingExecutor(io::Plant& plant, rt::LoopConfig config,
                                   const std::atomic<bool>* abort)
    : plant_(plant), config_(config), abort_(abort) {}

std::unique_ptr<rt::Job> BlockingExecutor::execute(std::unique_ptr<rt::Job> job) {
  rt::run_blocking(plant_, *job, config_, abort_);
  return job;
}

LoopExecutor::LoopExecutor(rt::Loop& loop, std::function<bool()> abort_requested)
    : loop_(loop), abort_requested_(std::move(abort_requested)) {}

std::unique_ptr<rt::Job> LoopExecutor::execute(std::unique_ptr<rt::Job> job) {
  const rt::Job* const mine = job.get();
  const auto freed_before = loop_.jobs_freed_on_loop();
  // The mailbox holds 64 commands and has one submitter; full means the loop thread is gone.
  if (!loop_.submit(job)) throw std::runtime_error("the loop's command mailbox is full");
  if (abort_requested_ && abort_requested_()) loop_.abort();
  for (;;) {
    const std::uint32_t seen = loop_.returns();
    while (auto done = loop_.take_finished()) {
      if (done.get() == mine) {
        done->recording.trim();
        return done;
      }
      // Not ours (a job left over from an earlier owner): it is freed here, off the loop.
    }
    if (loop_.jobs_freed_on_loop() != freed_before)
      throw std::runtime_error("the loop freed the job itself (its return ring stayed full)");
    loop_.wait_for_return(seen);
  }
}

}  // namespace shakelab::jobs

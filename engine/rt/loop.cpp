#include "engine/rt/loop.hpp"

#include "engine/enum_tables.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <chrono>

namespace shakelab::rt {

const char* to_string(LoopState s) noexcept { return enum_name(s); }

namespace {

double seconds_between(std::int64_t t0_ns, std::int64_t t1_ns) noexcept {
  return static_cast<double>(t1_ns - t0_ns) * 1e-9;
}

// A hardware table is always paced by the wall clock; fast pacing exists for simulation (and
// an emulator in lockstep).
bool pacing_allowed(const io::Plant& plant, Pacing p) noexcept {
  return p != Pacing::kFast || plant.supports_fast_pacing();
}

// The one place a cycle is timed, for the loop thread and run_blocking alike: waits for the
// deadline when paced, runs `body(overrun_streak)`, and records compute time, lateness and
// overrun.
template <typename Body>
CycleReport timed_cycle(Pacer& pacer, bool paced, LoopStats& stats, Body&& body) noexcept {
  const double lateness_s = paced ? pacer.wait() : -1.0;
  const std::int64_t t0 = Pacer::now_ns();
  const CycleReport report = body(paced ? pacer.overrun_streak() : 0);
  const std::int64_t t1 = Pacer::now_ns();
  const bool overrun = paced && pacer.end_cycle();
  stats.record_cycle(seconds_between(t0, t1), lateness_s, overrun);
  return report;
}

LoopEvent trip_event(const Job& j) noexcept {
  LoopEvent e;
  e.type = LoopEventType::kInterlockTrip;
  e.job_id = j.id;
  e.t_s = j.abort.t_s;
  e.reason = j.abort.trip.reason;
  e.channel = j.abort.trip.channel;
  e.value = j.abort.trip.value;
  e.limit = j.abort.trip.limit;
  return e;
}

LoopEvent finished_event(const Job& j) noexcept {
  LoopEvent e;
  e.type = LoopEventType::kJobFinished;
  e.job_id = j.id;
  e.status = j.status;
  e.t_s = j.recording.samples > 0 ? j.recording.t[j.recording.samples - 1] : 0.0;
  e.reason = j.abort.trip.reason;
  e.channel = j.abort.trip.channel;
  e.value = j.abort.trip.value;
  e.limit = j.abort.trip.limit;
  return e;
}

}  // namespace

Loop::Loop(io::Plant& plant, const LoopConfig& config)
    : plant_(plant),
      config_(config),
      mailbox_(config.command_capacity, config.return_capacity),
      telemetry_(config.telemetry_capacity),
      events_(config.event_capacity),
      runner_(config.max_rms_window_samples),
      pacer_(plant.dt_s(), config.spin_s) {}

Loop::~Loop() {
  stop();
  for (std::size_t i = 0; i < pending_count_; ++i) delete pending_returns_[i];
  pending_count_ = 0;
  Job* j = nullptr;
  while (mailbox_.finished.try_pop(j)) delete j;
  Command c;
  while (mailbox_.commands.try_pop(c)) delete c.job;
}

RtPrivileges Loop::start() {
  if (thread_.joinable()) return privileges_;
  privileges_ = RtPrivileges{};
  if (config_.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      privileges_.memory_locked = true;
    } else {
      privileges_.mlock_errno = errno;
    }
  }
  stop_requested_ = false;
  thread_ = std::thread([this] { thread_main(); });
  // Only a loop paced by default asks for SCHED_FIFO: a fast-paced job runs flat out, and at
  // real-time priority it would take a whole core from the rest of the service.
  if (config_.sched_priority > 0 && config_.pacing == Pacing::kRealtime) {
    sched_param sp{};
    sp.sched_priority = config_.sched_priority;
    const int rc = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &sp);
    privileges_.sched_fifo = rc == 0;
    privileges_.sched_errno = rc;
  }
  return privileges_;
}

void Loop::stop() {
  if (!thread_.joinable()) return;
  while (!send(Command{CommandType::kStop, nullptr})) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  thread_.join();
  // The thread is gone: its side of the rings is ours now.
  for (std::size_t i = 0; i < pending_count_; ++i) {
    if (!mailbox_.finished.try_push(pending_returns_[i])) delete pending_returns_[i];
  }
  pending_count_ = 0;
  notify_return();
}

bool Loop::send(const Command& c) {
  std::lock_guard<std::mutex> lock(producer_mutex_);
  if (!mailbox_.commands.try_push(c)) return false;
  mailbox_.notify();
  return true;
}

bool Loop::submit(std::unique_ptr<Job>& job) {
  if (!job) return false;
  if (!send(Command{CommandType::kStartJob, job.get()})) return false;
  (void)job.release();  // the loop owns it now
  return true;
}

bool Loop::abort() { return send(Command{CommandType::kAbort, nullptr}); }

bool Loop::reset_fault() { return send(Command{CommandType::kResetFault, nullptr}); }

std::unique_ptr<Job> Loop::take_finished() {
  std::lock_guard<std::mutex> lock(consumer_mutex_);
  Job* j = nullptr;
  if (!mailbox_.finished.try_pop(j)) return nullptr;
  return std::unique_ptr<Job>(j);
}

void Loop::emit(const LoopEvent& e) noexcept {
  if (!events_.try_push(e)) events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void Loop::notify_return() noexcept {
  returns_.fetch_add(1, std::memory_order_release);
  returns_.notify_all();
}

void Loop::give_back(Job* job) noexcept {
  if (job == nullptr) return;
  flush_returns();
  if (pending_count_ == 0 && mailbox_.finished.try_push(job)) {
    notify_return();
    return;
  }
  if (pending_count_ < kMaxPendingReturns) {
    pending_returns_[pending_count_++] = job;
    return;
  }
  // The owner has stopped collecting jobs: freeing here is not real-time safe, but keeping
  // memory forever is worse. Counted so the server can report it.
  delete job;
  freed_on_loop_.fetch_add(1, std::memory_order_relaxed);
  notify_return();  // a waiting owner must learn its job is gone (jobs_freed_on_loop)
}

void Loop::flush_returns() noexcept {
  std::size_t sent = 0;
  while (sent < pending_count_ && mailbox_.finished.try_push(pending_returns_[sent])) ++sent;
  if (sent == 0) return;
  for (std::size_t i = sent; i < pending_count_; ++i)
    pending_returns_[i - sent] = pending_returns_[i];
  pending_count_ -= sent;
  notify_return();
}

void Loop::start_job(Job* job) noexcept {
  if (job == nullptr) return;
  LoopEvent e;
  e.job_id = job->id;
  e.t_s = plant_t_.load(std::memory_order_relaxed);
  const Pacing pacing = job->pacing.value_or(config_.pacing);
  if (state_.load(std::memory_order_relaxed) == LoopState::kFault ||
      !pacing_allowed(plant_, pacing)) {
    job->status = JobStatus::kRefused;
    e.type = LoopEventType::kStartRefused;
    e.status = job->status;
    emit(e);
    give_back(job);
    return;
  }
  bool ok = true;
  if (job->on_start) {
    try {
      job->on_start(plant_);
    } catch (...) {
      ok = false;  // exceptions never cross the loop: the job fails instead
    }
  }
  if (!ok || !runner_.begin(*job, plant_)) {
    job->status = JobStatus::kFailed;
    emit(finished_event(*job));
    give_back(job);
    return;
  }
  paced_ = false;  // on_start may have taken any time: re-base the deadlines
  progress_.store(0.0, std::memory_order_relaxed);
  job_id_.store(job->id, std::memory_order_release);
  state_.store(LoopState::kRunning, std::memory_order_release);
  // The job's own clock: on_start may have reset the plant.
  e.t_s = plant_.read().t_s;
  e.type = LoopEventType::kJobStarted;
  e.status = JobStatus::kPending;
  emit(e);
}

void Loop::finish_job() noexcept {
  Job* job = runner_.job();
  runner_.release();
  if (job == nullptr) return;
  emit(finished_event(*job));
  const bool fault =
      job->status == JobStatus::kAborted && job->abort.trip.reason != TripReason::kOperator;
  job_id_.store(0, std::memory_order_release);
  state_.store(fault ? LoopState::kFault : LoopState::kIdle, std::memory_order_release);
  give_back(job);
}

void Loop::handle_idle_command(const Command& c) noexcept {
  switch (c.type) {
    case CommandType::kStartJob:
      start_job(c.job);
      break;
    case CommandType::kResetFault:
      if (state_.load(std::memory_order_relaxed) == LoopState::kFault) {
        state_.store(LoopState::kIdle, std::memory_order_release);
        LoopEvent e;
        e.type = LoopEventType::kFaultCleared;
        e.t_s = plant_t_.load(std::memory_order_relaxed);
        emit(e);
      }
      break;
    case CommandType::kStop:
      stop_requested_ = true;
      break;
    case CommandType::kAbort:
      break;  // nothing to abort
  }
}

void Loop::handle_busy_command(const Command& c) noexcept {
  LoopEvent e;
  e.job_id = job_id_.load(std::memory_order_relaxed);
  e.t_s = plant_t_.load(std::memory_order_relaxed);
  switch (c.type) {
    case CommandType::kStartJob:
      // One job at a time: the newcomer goes straight back, refused.
      if (c.job != nullptr) {
        c.job->status = JobStatus::kRefused;
        e.type = LoopEventType::kStartRefused;
        e.job_id = c.job->id;
        e.status = JobStatus::kRefused;
        emit(e);
        give_back(c.job);
      }
      break;
    case CommandType::kAbort:
      runner_.request_abort();
      break;
    case CommandType::kResetFault:
      e.type = LoopEventType::kResetRefused;
      emit(e);
      break;
    case CommandType::kStop:
      // Stopping mid-job still takes the safe path: abort, settle, then leave.
      stop_requested_ = true;
      runner_.request_abort();
      break;
  }
}

void Loop::run_cycle(Pacing pacing) noexcept {
  const bool paced = pacing == Pacing::kRealtime;
  if (paced && !paced_) pacer_.resync();
  paced_ = paced;
  const TelemetryOut out{&telemetry_, &telemetry_dropped_};
  const CycleReport report = timed_cycle(pacer_, paced, stats_, [&](int overrun_streak) {
    if (runner_.job() != nullptr) return runner_.step(plant_, overrun_streak, out);
    const bool hold =
        config_.idle_hold && state_.load(std::memory_order_relaxed) != LoopState::kFault;
    runner_.idle_step(plant_, config_.idle, hold, config_.idle_telemetry ? out : TelemetryOut{});
    return CycleReport{};
  });
  plant_t_.store(plant_.read().t_s, std::memory_order_relaxed);

  if (runner_.job() == nullptr) return;
  progress_.store(runner_.progress(), std::memory_order_relaxed);
  if (report.tripped_now) {
    emit(trip_event(*runner_.job()));
    state_.store(LoopState::kFading, std::memory_order_release);
  }
  if (report.finished) finish_job();
}

void Loop::thread_main() noexcept {
  paced_ = false;
  Command c;
  for (;;) {
    flush_returns();
    if (runner_.job() == nullptr) {
      while (runner_.job() == nullptr && mailbox_.commands.try_pop(c)) handle_idle_command(c);
      if (runner_.job() != nullptr) continue;
      if (stop_requested_) break;
      if (config_.pacing == Pacing::kRealtime) {
        run_cycle(Pacing::kRealtime);  // idle hold, paced
      } else {
        paced_ = false;
        // Sleep until a command arrives: no spinning while idle in fast pacing.
        const std::uint32_t seen = mailbox_.wake.load(std::memory_order_acquire);
        if (mailbox_.commands.empty_approx()) mailbox_.wake.wait(seen, std::memory_order_acquire);
      }
      continue;
    }
    while (runner_.job() != nullptr && mailbox_.commands.try_pop(c)) handle_busy_command(c);
    run_cycle(runner_.job()->pacing.value_or(config_.pacing));
  }
  // Jobs still queued behind the stop command go back unstarted.
  while (mailbox_.commands.try_pop(c)) {
    if (c.type == CommandType::kStartJob && c.job != nullptr) {
      c.job->status = JobStatus::kRefused;
      give_back(c.job);
    }
  }
  flush_returns();
}

JobStatus run_blocking(io::Plant& plant, Job& job, const LoopConfig& config,
                       const std::atomic<bool>* abort, LoopStats* stats) {
  const Pacing pacing = job.pacing.value_or(config.pacing);
  if (!pacing_allowed(plant, pacing)) {
    job.status = JobStatus::kRefused;
    return job.status;
  }
  if (job.on_start) job.on_start(plant);
  JobRunner runner(config.max_rms_window_samples);
  if (!runner.begin(job, plant)) return job.status;
  LoopStats local;
  LoopStats& st = stats != nullptr ? *stats : local;
  const bool paced = pacing == Pacing::kRealtime;
  Pacer pacer(plant.dt_s(), config.spin_s);
  for (;;) {
    if (abort != nullptr && abort->load(std::memory_order_relaxed)) runner.request_abort();
    const CycleReport report = timed_cycle(pacer, paced, st, [&](int overrun_streak) {
      return runner.step(plant, overrun_streak, TelemetryOut{});
    });
    if (report.finished) break;
  }
  job.recording.trim();
  return job.status;
}

}  // namespace shakelab::rt

#include "server/telemetry/pump.hpp"

#include <chrono>
#include <vector>

namespace shakelab::server::telemetry {

Pump::Pump(rt::Loop& loop, Hub& hub, CurrentJob current_job, StateChanged state_changed,
           TripDetail trip_detail)
    : loop_(loop),
      hub_(hub),
      current_job_(std::move(current_job)),
      state_changed_(std::move(state_changed)),
      trip_detail_(std::move(trip_detail)),
      buf_(4096) {}

Pump::~Pump() { stop(); }

void Pump::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { main(); });
}

void Pump::stop() {
  stop_ = true;
  wake();
  if (thread_.joinable()) thread_.join();
}

void Pump::request_state() noexcept {
  state_asked_.store(true, std::memory_order_release);
  wake();
}

void Pump::wake() noexcept {
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

bool Pump::loop_may_produce() const {
  // In realtime pacing the loop cycles at idle too (idle hold, idle telemetry); the loop's own
  // 10 kHz dwarfs a 500 Hz drain.
  if (loop_.config().pacing == rt::Pacing::kRealtime) return true;
  const auto st = loop_.state();
  if (st == rt::LoopState::kRunning || st == rt::LoopState::kFading) return true;
  if (loop_.current_job_id() != 0) return true;
  return current_job_ && current_job_().has_value();  // queued, between passes or starting
}

void Pump::main() {
  using Clock = std::chrono::steady_clock;
  rt::LoopState last_state = loop_.state();
  auto busy_until = Clock::now() + kLinger;
  while (!stop_) {
    // Read before the checks below: a wake() after them changes it, so the wait at the end
    // returns at once instead of missing that wake.
    const std::uint32_t seen = wake_.load(std::memory_order_acquire);
    // State first, then the rings: the loop emits a job's events before it changes state or
    // hands the job back, so what is drained after reading a new state includes them, and a
    // viewer gets "job_finished" before the table's "idle" (never the other way round).
    const auto st = loop_.state();
    const bool asked = state_asked_.exchange(false, std::memory_order_acq_rel);
    const bool samples = drain_samples();
    const bool events = drain_events();
    if (st != last_state || asked) {
      last_state = st;
      if (state_changed_) state_changed_();
    }
    if (samples || events) {
      busy_until = Clock::now() + kLinger;
      continue;
    }
    if (stop_) break;
    if (loop_may_produce() || Clock::now() < busy_until) {
      std::this_thread::sleep_for(kDrainPeriod);
      continue;
    }
    rests_.fetch_add(1, std::memory_order_relaxed);
    wake_.wait(seen, std::memory_order_acquire);
    busy_until = Clock::now() + kLinger;
  }
}

bool Pump::drain_samples() {
  auto& buf = buf_;
  bool any = false;
  for (;;) {
    const std::size_t n = loop_.telemetry().pop_bulk(buf.data(), buf.size());
    if (n == 0) return any;
    any = true;
    const auto job = current_job_ ? current_job_() : std::nullopt;
    const rt::JobKind kind = job ? job->kind : rt::JobKind::kRun;
    std::size_t i = 0;
    while (i < n) {
      // Frames never mix jobs: cut at every change of job id.
      const auto id = buf[i].job_id;
      const std::size_t first = i;
      while (i < n && buf[i].job_id == id) ++i;
      hub_.push(buf.data() + first, i - first, kind, static_cast<long long>(id));
    }
  }
}

bool Pump::drain_events() {
  bool any = false;
  rt::LoopEvent ev;
  while (loop_.events().try_pop(ev)) {
    any = true;
    api::TelemetryEventView v;
    v.t_s = ev.t_s;
    const auto job = current_job_ ? current_job_() : std::nullopt;
    if (ev.job_id)
      v.job =
          api::JobRef{job ? job->kind : rt::JobKind::kRun, static_cast<std::int64_t>(ev.job_id)};
    // The event's name is the loop's own (rt::to_string); the others never reach a viewer.
    switch (ev.type) {
      case rt::LoopEventType::kJobFinished:
        hub_.flush();
        v.detail = rt::to_string(ev.status);
        break;
      case rt::LoopEventType::kInterlockTrip:
        v.reason = rt::to_string(ev.reason);
        v.detail = trip_detail_(rt::Trip{ev.reason, ev.value, ev.limit, ev.channel});
        break;
      case rt::LoopEventType::kJobStarted:
      case rt::LoopEventType::kFaultCleared:
        break;
      default:
        continue;
    }
    v.event = rt::to_string(ev.type);
    hub_.broadcast(api::telemetry_event(v).dump());
  }
  return any;
}

}  // namespace shakelab::server::telemetry

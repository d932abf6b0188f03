#include "server/telemetry/pump.hpp"

#include <chrono>
#include <vector>

namespace shakelab::server::telemetry {

namespace {
// Empty rings: look again after this. 2 ms is 20 loop cycles, far below a 40 ms frame.
constexpr auto kIdlePeriod = std::chrono::milliseconds(2);
}  // namespace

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
  if (thread_.joinable()) thread_.join();
}

void Pump::main() {
  rt::LoopState last_state = loop_.state();
  while (!stop_) {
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
    if (!samples && !events) std::this_thread::sleep_for(kIdlePeriod);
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

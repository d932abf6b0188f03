#include "server/lab/job_scheduler.hpp"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "api/problem.hpp"
#include "storage/time.hpp"

namespace shakelab::server::lab {

// The worker's view of the scheduler for one ticket.
class JobScheduler::Control final : public JobControl {
 public:
  explicit Control(JobScheduler& s)
      : s_(s), executor_(s.loop_, [this] { return abort_requested(); }) {}
  jobs::Executor& executor() override { return executor_; }
  bool abort_requested() const override {
    std::lock_guard lk(s_.mu_);
    return s_.abort_requested_;
  }
  void begin_pass(int index, int count) override {
    std::lock_guard lk(s_.mu_);
    const int n = std::max(1, count);
    s_.progress_span_ = 1.0 / n;
    s_.progress_base_ = static_cast<double>(std::clamp(index, 0, n)) / n;
  }
  bool shutting_down() const override {
    std::lock_guard lk(s_.mu_);
    return s_.stopping_;
  }
  void finishing(const std::optional<Fault>& fault) override {
    {
      std::lock_guard lk(s_.mu_);
      s_.finishing_ = true;
      s_.progress_high_ = 1.0;
      if (fault) s_.fault_ = fault;
    }
    if (s_.changed_) s_.changed_();
  }

 private:
  JobScheduler& s_;
  jobs::LoopExecutor executor_;
};

JobScheduler::JobScheduler(rt::Loop& loop, Work work, Fail fail, Changed changed)
    : loop_(loop), work_(std::move(work)), fail_(std::move(fail)), changed_(std::move(changed)) {}

JobScheduler::~JobScheduler() { stop(); }

void JobScheduler::start() {
  std::lock_guard lk(mu_);
  if (worker_.joinable() || stopping_) return;
  worker_ = std::thread([this] { worker_main(); });
}

void JobScheduler::stop() {
  {
    std::lock_guard lk(mu_);
    if (stopping_ && !worker_.joinable()) return;
    stopping_ = true;
    abort_requested_ = true;
  }
  cv_.notify_all();
  left_cv_.notify_all();
  loop_.abort();  // the job on the loop fades out; LoopExecutor re-sends it behind a new start
  if (worker_.joinable()) worker_.join();
}

// ------------------------------------------------------------------------------ admission

JobScheduler::Admission JobScheduler::admit(rt::JobKind kind) {
  std::unique_lock lk(mu_);
  // A finishing job is already reported finished (or about to be): wait for the worker to let
  // go of it rather than refuse. Bounded: an archive write that hangs still gets a 409.
  left_cv_.wait_for(lk, kFinishingWait,
                    [&] { return !(current_ && finishing_ && queue_.empty()) || stopping_; });
  if (stopping_) throw api::conflict("the server is shutting down");
  if (fault_)
    throw api::conflict("the table is in fault (" + fault_->reason + ": " + fault_->detail +
                        "); clear it with POST /api/v1/table/reset");
  if (const auto j = head_locked())
    throw api::conflict(std::string("the table is busy with ") + rt::to_string(j->kind) + " " +
                        std::to_string(j->id));
  if (reserved_) throw api::conflict("the table is busy: another job is being admitted");
  reserved_ = true;
  return Admission(this, kind);
}

JobScheduler::Admission::~Admission() {
  if (s_ == nullptr) return;
  std::lock_guard lk(s_->mu_);
  s_->reserved_ = false;
}

void JobScheduler::Admission::commit(std::int64_t id) {
  JobScheduler* s = s_;
  s_ = nullptr;
  {
    std::lock_guard lk(s->mu_);
    s->reserved_ = false;
    s->queue_.push_back({kind_, id});
    s->abort_requested_ = false;
  }
  s->cv_.notify_all();
  if (s->changed_) s->changed_();
}

bool JobScheduler::abort(const JobTicket& t) {
  {
    std::lock_guard lk(mu_);
    const bool ours = (current_ == t && !finishing_) || (!queue_.empty() && queue_.front() == t);
    if (!ours) return false;
    abort_requested_ = true;
  }
  // Sent after the flag: a start submitted before it is aborted by this command, one submitted
  // after it sees the flag (LoopExecutor).
  loop_.abort();
  return true;
}

void JobScheduler::reset_fault() {
  {
    std::unique_lock lk(mu_);
    left_cv_.wait_for(lk, kFinishingWait, [&] { return !(current_ && finishing_) || stopping_; });
    if (!fault_) throw api::conflict("the table is not in fault");
    if (current_) throw api::conflict("a job is still settling; try again in a moment");
    if (!loop_.reset_fault())
      throw api::conflict("the loop's command mailbox is full; try again in a moment");
    fault_.reset();
  }
  if (changed_) changed_();
}

// ------------------------------------------------------------------------------ worker

void JobScheduler::worker_main() {
  for (;;) {
    JobTicket t;
    {
      std::unique_lock lk(mu_);
      cv_.wait(lk, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      t = queue_.front();
      queue_.pop_front();
      current_ = t;
      progress_base_ = progress_high_ = 0.0;
      progress_span_ = 1.0;
      finishing_ = false;
    }
    if (changed_) changed_();
    run_one(t);
    {
      std::lock_guard lk(mu_);
      current_.reset();
      finishing_ = false;
    }
    left_cv_.notify_all();
    if (changed_) changed_();
  }
}

void JobScheduler::run_one(const JobTicket& t) {
  Control control(*this);
  JobEnd end;
  const auto started = std::chrono::steady_clock::now();
  spdlog::info("job start: {} {}", rt::to_string(t.kind), t.id);
  try {
    end = work_(t, control);
  } catch (const std::exception& e) {
    spdlog::error("{} {} failed: {}", rt::to_string(t.kind), t.id, e.what());
    control.finishing(std::nullopt);
    try {
      if (fail_) fail_(t, e.what());
    } catch (const std::exception& e2) {
      spdlog::error("archiving the failure of {} {} failed: {}", rt::to_string(t.kind), t.id,
                    e2.what());
    }
    end.status = storage::RunStatus::kFailed;
  }
  // The loop enters fault only through a tripped job, which is back by now: if the work could
  // not say why (it failed after the trip), the table is in fault all the same.
  if (!end.fault && loop_.state() == rt::LoopState::kFault)
    end.fault = Fault{"unknown", "the loop is in fault", storage::now_rfc3339()};
  // One line per job a lab can grep or collect: what, which, how long, how it ended and why.
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (end.fault)
    spdlog::warn("job end: {} {} {} after {:.3f} s wall; interlock {}: {}", rt::to_string(t.kind),
                 t.id, storage::to_string(end.status), wall_s, end.fault->reason,
                 end.fault->detail);
  else
    spdlog::info("job end: {} {} {} after {:.3f} s wall", rt::to_string(t.kind), t.id,
                 storage::to_string(end.status), wall_s);
  std::lock_guard lk(mu_);
  if (end.fault) fault_ = end.fault;
  counts_[{t.kind, end.status}]++;
}

// ------------------------------------------------------------------------------ status

std::optional<JobTicket> JobScheduler::head_locked() const {
  if (current_ && !finishing_) return current_;
  if (!queue_.empty()) return queue_.front();
  return std::nullopt;
}

double JobScheduler::progress_locked(const JobTicket& t) const {
  if (current_ != t) return 0.0;
  const bool on_loop = loop_.current_job_id() == static_cast<std::uint64_t>(t.id);
  const double p = progress_base_ + progress_span_ * (on_loop ? loop_.progress() : 0.0);
  // Between passes (and while a pass is archived) the loop reports no job: never go back.
  progress_high_ = std::clamp(p, progress_high_, 1.0);
  return progress_high_;
}

double JobScheduler::progress_of(const JobTicket& t) const {
  std::lock_guard lk(mu_);
  return progress_locked(t);
}

TableState JobScheduler::state() const {
  std::lock_guard lk(mu_);
  if (fault_) return TableState::kFault;
  const auto j = head_locked();
  if (!j) return TableState::kIdle;
  return j->kind == rt::JobKind::kIdentification ? TableState::kIdentifying : TableState::kRunning;
}

std::optional<JobTicket> JobScheduler::current_job() const {
  std::lock_guard lk(mu_);
  return head_locked();
}

TableStatus JobScheduler::status() const {
  TableStatus s;
  s.state = state();
  std::lock_guard lk(mu_);
  s.job = head_locked();
  s.fault = fault_;
  if (s.job) {
    s.progress = progress_locked(*s.job);
    if (loop_.current_job_id() == static_cast<std::uint64_t>(s.job->id) && current_ == s.job)
      s.elapsed_s = loop_.plant_time_s();
  }
  return s;
}

JobScheduler::JobCounts JobScheduler::job_counts() const {
  std::lock_guard lk(mu_);
  return counts_;
}

}  // namespace shakelab::server::lab

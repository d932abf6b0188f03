#pragma once
/// @file The job queue of one table: admission (409 when busy or in fault), one worker thread
/// that takes the next job and hands it to the job work, abort and fault bookkeeping, and the
/// table's state and progress. Wake-ups are by condition variable (new job, stop) and by the
/// loop's return counter (a pass finished; jobs::LoopExecutor): nothing polls. The scheduler's
/// mutex guards its own fields only: it is never held across the loop, the archive or the job
/// work, and admission reserves the table before the archive insert and commits after it.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "engine/enum_names.hpp"
#include "engine/jobs/executor.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/loop.hpp"
#include "storage/records.hpp"

namespace shakelab::server::lab {

/// A job of the queue: its kind and archive id (identifications and runs number separately).
struct JobTicket {
  rt::JobKind kind = rt::JobKind::kRun;
  std::int64_t id = 0;
  bool operator==(const JobTicket&) const = default;
};

/// The table as the API names it (CONTRACT.md).
enum class TableState { kIdle, kIdentifying, kRunning, kFault };
/// Its one name table (engine/enum_names.hpp): /table's state, telemetry, /metrics' labels.
inline constexpr EnumNames<TableState, 4> kTableStateNames{
    {{TableState::kIdle, "idle"},
     {TableState::kIdentifying, "identifying"},
     {TableState::kRunning, "running"},
     {TableState::kFault, "fault"}}};
constexpr const auto& enum_names(TableState) noexcept { return kTableStateNames; }
static_assert(enum_table_complete_to(TableState::kFault));
[[nodiscard]] constexpr const char* to_string(TableState s) noexcept { return enum_name(s); }

/// Why the table is in fault: the trip that put it there.
struct Fault {
  std::string reason;  ///< rt::to_string(TripReason), or "unknown"
  std::string detail;
  std::string at;  ///< RFC 3339
};

/// What a job's work reports back to the scheduler when it returns.
struct JobEnd {
  /// The archive status the job ended in, for the log and the counters: completed, aborted,
  /// failed or interrupted (an identification's ends have the same values and names; a test
  /// ties storage's two tables).
  storage::RunStatus status = storage::RunStatus::kFailed;
  std::optional<Fault> fault;  ///< a trip that leaves the table in fault
};

/// What the worker gives the job work for one ticket (worker thread only).
class JobControl {
 public:
  virtual ~JobControl() = default;
  /// Executes one pass on the loop and returns it finished (jobs::LoopExecutor).
  virtual jobs::Executor& executor() = 0;
  /// An operator abort (or the server's stop) was requested for this job.
  [[nodiscard]] virtual bool abort_requested() const = 0;
  /// Pass `index` of `count` is about to run: progress = (index + loop progress) / count.
  virtual void begin_pass(int index, int count) = 0;
  /// The server is shutting down: an abort now is an interruption, not an operator's.
  [[nodiscard]] virtual bool shutting_down() const = 0;
  /// The job is off the loop and its outcome is about to be archived (call it before the
  /// archive write that makes it finished). From here the job no longer makes the table busy:
  /// the table reports idle (or `fault`, which takes effect at once), and admission waits the
  /// few milliseconds until the worker lets go of the job instead of answering 409 (issue 12:
  /// once GET /runs/{id} says finished, the next POST is accepted).
  virtual void finishing(const std::optional<Fault>& fault) = 0;
};

/// Point-in-time status of the table, for views and telemetry.
struct TableStatus {
  TableState state = TableState::kIdle;
  std::optional<JobTicket> job;  ///< current, else the first queued
  double progress = 0.0;         ///< of `job`, 0..1, never decreasing while it runs
  double elapsed_s = 0.0;        ///< plant time of `job` while it is on the loop
  std::optional<Fault> fault;
};

class JobScheduler {
 public:
  /// Does one ticket: prepare, execute through control.executor(), archive. Exceptions are
  /// the job's failure: the scheduler calls `fail` with the message.
  using Work = std::function<JobEnd(const JobTicket&, JobControl&)>;
  using Fail = std::function<void(const JobTicket&, const std::string& what)>;
  /// Called (outside the mutex) after every change of the table's state or job.
  using Changed = std::function<void()>;

  JobScheduler(rt::Loop& loop, Work work, Fail fail, Changed changed);
  ~JobScheduler();  ///< stop()
  JobScheduler(const JobScheduler&) = delete;
  JobScheduler& operator=(const JobScheduler&) = delete;

  void start();  ///< spawns the worker
  /// Refuses new jobs, aborts the current one, joins the worker. Queued jobs stay queued in the
  /// archive (start-up recovery marks them interrupted). Idempotent.
  void stop();

  /// The table reserved for one new job until commit() or destruction.
  class Admission {
   public:
    Admission(Admission&& o) noexcept : s_(o.s_), kind_(o.kind_) { o.s_ = nullptr; }
    Admission(const Admission&) = delete;
    Admission& operator=(const Admission&) = delete;
    ~Admission();
    /// Queues the job under its archive id and wakes the worker.
    void commit(std::int64_t id);

   private:
    friend class JobScheduler;
    Admission(JobScheduler* s, rt::JobKind k) : s_(s), kind_(k) {}
    JobScheduler* s_;
    rt::JobKind kind_;
  };
  /// Reserves the table: throws api::ApiError 409 when stopping, in fault, busy or reserved.
  /// A job that is only being archived (JobControl::finishing) is waited for, up to
  /// kFinishingWait, not refused.
  [[nodiscard]] Admission admit(rt::JobKind kind);
  static constexpr std::chrono::seconds kFinishingWait{5};

  /// Aborts the queued or current job `t` (the loop fades it out): false when `t` is neither.
  bool abort(const JobTicket& t);
  /// Clears a fault: 409 when not in fault or a job is still settling. The loop takes the
  /// reset before any later start, so the table is idle at once.
  void reset_fault();

  [[nodiscard]] TableStatus status() const;
  [[nodiscard]] TableState state() const;
  [[nodiscard]] std::optional<JobTicket> current_job() const;
  /// Progress of `t` (0 unless it is the current job).
  [[nodiscard]] double progress_of(const JobTicket& t) const;
  /// Finished jobs by kind and archive status ({run, completed} -> n), for /metrics.
  using JobCounts = std::map<std::pair<rt::JobKind, storage::RunStatus>, std::uint64_t>;
  [[nodiscard]] JobCounts job_counts() const;

 private:
  class Control;
  void worker_main();
  void run_one(const JobTicket& t);
  std::optional<JobTicket> head_locked() const;
  double progress_locked(const JobTicket& t) const;

  rt::Loop& loop_;
  Work work_;
  Fail fail_;
  Changed changed_;

  mutable std::mutex mu_;            // guards the fields below only
  std::condition_variable cv_;       // worker: a job was queued, or stop
  std::condition_variable left_cv_;  // admission: the worker let go of a finishing job
  std::deque<JobTicket> queue_;
  std::optional<JobTicket> current_;
  bool reserved_ = false;
  bool abort_requested_ = false;
  bool finishing_ = false;  // current_ is off the loop and being archived
  bool stopping_ = false;
  std::optional<Fault> fault_;
  double progress_base_ = 0.0;          // fraction done before the pass now on the loop
  double progress_span_ = 1.0;          // share of the whole each pass takes
  mutable double progress_high_ = 0.0;  // highest progress reported for the current job
  JobCounts counts_;
  std::thread worker_;
};

}  // namespace shakelab::server::lab

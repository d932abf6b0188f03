// The job scheduler of one table: admission (409 when busy, reserved or in fault, nothing
// changed), one worker, abort of the current or queued job, fault and reset, progress; and the
// whole lab over a real loop on a fake plant with an in-memory archive.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "../telemetry/fake_client.hpp"
#include "api/problem.hpp"
#include "fake_plant.hpp"
#include "server/lab/job_scheduler.hpp"
#include "server/lab/lab.hpp"
#include "server/telemetry/hub.hpp"

namespace shakelab::server {
namespace {
using lab::JobTicket;
using nlohmann::json;

// The test waits for the worker by condition; a generous deadline turns a hang into a failure.
bool eventually(const std::function<bool()>& pred, double timeout_s = 20.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

int status_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const api::ApiError& e) {
    return e.status();
  }
  return 0;
}

rt::LoopConfig fast_loop() {
  rt::LoopConfig c;
  c.pacing = rt::Pacing::kFast;
  c.sched_priority = 0;
  c.lock_memory = false;
  return c;
}

// ---------------------------------------------------------------- the scheduler alone

// A job's work the test drives by hand: it blocks until released, then reports what it saw.
struct ScriptedWork {
  std::mutex mu;
  std::condition_variable cv;
  bool release = false;
  bool saw_abort = false;
  int started = 0;
  lab::JobEnd end{storage::RunStatus::kCompleted, std::nullopt};
  bool throws = false;

  lab::JobEnd operator()(const JobTicket&, lab::JobControl& c) {
    c.begin_pass(1, 2);  // the second of two passes: half done before it reaches the loop
    std::unique_lock lk(mu);
    ++started;
    cv.notify_all();
    cv.wait(lk, [&] { return release; });
    saw_abort = c.abort_requested();
    if (throws) throw std::runtime_error("post-processing failed");
    return end;
  }
  void wait_started(int n) {
    std::unique_lock lk(mu);
    cv.wait(lk, [&] { return started >= n; });
  }
  void go() {
    std::lock_guard lk(mu);
    release = true;
    cv.notify_all();
  }
};

struct SchedulerRig {
  testing::FakePlant plant;
  rt::Loop loop{plant, fast_loop()};
  ScriptedWork work;
  std::vector<std::string> failures;
  std::atomic<int> changes{0};
  lab::JobScheduler s{loop, std::ref(work),
                      [this](const JobTicket&, const std::string& w) { failures.push_back(w); },
                      [this] { ++changes; }};
  SchedulerRig() {
    loop.start();
    s.start();
  }
  ~SchedulerRig() {
    work.go();
    s.stop();
    loop.stop();
  }
  bool idle() { return s.state() == lab::TableState::kIdle && !s.current_job(); }
};

TEST(JobScheduler, OneJobAtATimeAndARefusedAdmissionChangesNothing) {
  SchedulerRig r;
  r.s.admit(rt::JobKind::kRun).commit(7);
  r.work.wait_started(1);
  EXPECT_EQ(r.s.state(), lab::TableState::kRunning);
  EXPECT_EQ(r.s.current_job(), (JobTicket{rt::JobKind::kRun, 7}));
  EXPECT_EQ(status_of([&] { (void)r.s.admit(rt::JobKind::kIdentification); }), 409);
  EXPECT_EQ(r.s.current_job(), (JobTicket{rt::JobKind::kRun, 7}));
  r.work.go();
  ASSERT_TRUE(eventually([&] { return r.idle(); }));
  EXPECT_EQ(r.s.job_counts().at({rt::JobKind::kRun, storage::RunStatus::kCompleted}), 1u);
  EXPECT_GE(r.changes.load(), 3);  // queued, started, finished
}

TEST(JobScheduler, AReservationHoldsOffOthersUntilCommittedOrDropped) {
  SchedulerRig r;
  {
    auto slot = r.s.admit(rt::JobKind::kRun);
    EXPECT_EQ(status_of([&] { (void)r.s.admit(rt::JobKind::kRun); }), 409);
  }  // dropped: the archive insert failed, say
  EXPECT_TRUE(r.idle());
  r.work.go();
  r.s.admit(rt::JobKind::kRun).commit(1);
  ASSERT_TRUE(eventually([&] {
    return r.s.job_counts().count({rt::JobKind::kRun, storage::RunStatus::kCompleted}) == 1;
  }));
}

TEST(JobScheduler, AbortReachesTheCurrentJobOnlyAndPassesShareTheProgress) {
  SchedulerRig r;
  r.s.admit(rt::JobKind::kRun).commit(3);
  r.work.wait_started(1);
  EXPECT_EQ(r.s.progress_of({rt::JobKind::kRun, 3}), 0.5);
  EXPECT_EQ(r.s.status().progress, 0.5);
  EXPECT_EQ(r.s.progress_of({rt::JobKind::kRun, 4}), 0.0);
  EXPECT_FALSE(r.s.abort({rt::JobKind::kRun, 4}));
  EXPECT_FALSE(r.s.abort({rt::JobKind::kIdentification, 3}));
  EXPECT_TRUE(r.s.abort({rt::JobKind::kRun, 3}));
  r.work.go();
  ASSERT_TRUE(eventually([&] { return r.idle(); }));
  EXPECT_TRUE(r.work.saw_abort);
}

TEST(JobScheduler, AFaultRefusesJobsUntilReset) {
  SchedulerRig r;
  r.work.end = {storage::RunStatus::kAborted,
                lab::Fault{"stroke", "stroke: value 0.15, limit 0.14", "now"}};
  r.work.go();
  EXPECT_EQ(status_of([&] { r.s.reset_fault(); }), 409);  // not in fault
  r.s.admit(rt::JobKind::kRun).commit(1);
  ASSERT_TRUE(
      eventually([&] { return r.s.state() == lab::TableState::kFault && !r.s.current_job(); }));
  EXPECT_EQ(r.s.status().fault->reason, "stroke");
  EXPECT_EQ(status_of([&] { (void)r.s.admit(rt::JobKind::kRun); }), 409);
  r.s.reset_fault();
  EXPECT_EQ(r.s.state(), lab::TableState::kIdle);
  EXPECT_FALSE(r.s.status().fault);
  EXPECT_EQ(r.s.job_counts().at({rt::JobKind::kRun, storage::RunStatus::kAborted}), 1u);
}

TEST(JobScheduler, AThrowingJobIsArchivedAsFailedAndFreesTheTable) {
  SchedulerRig r;
  r.work.throws = true;
  r.work.go();
  r.s.admit(rt::JobKind::kIdentification).commit(2);
  ASSERT_TRUE(eventually([&] {
    return r.s.job_counts().count({rt::JobKind::kIdentification, storage::RunStatus::kFailed}) == 1;
  }));
  ASSERT_TRUE(eventually([&] { return r.idle(); }));
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0], "post-processing failed");
}

// ---------------------------------------------------------------- the lab on a fake plant

json open_loop_spec(double volts, double duration_s, double freq_hz) {
  json samples = json::array();
  const int n = static_cast<int>(std::lround(duration_s / 1e-4));
  for (int i = 0; i < n; ++i)
    samples.push_back(freq_hz > 0 ? volts * std::sin(2 * M_PI * freq_hz * i * 1e-4) : volts);
  return {
      {"name", "drive"},
      {"controller", {{"kind", "open_loop"}, {"drive", {{"dt_s", 1e-4}, {"samples_v", samples}}}}}};
}

struct LabRig {
  Config cfg = [] {
    Config c;
    c.interlocks.frozen_cycles = 0;  // the fake plant is noise-free
    return c;
  }();
  storage::Archive archive{":memory:"};
  telemetry::Hub hub{telemetry::HubSettings{}};
  testing::FakePlant plant;
  rt::Loop loop{plant, fast_loop()};
  lab::Lab lab{cfg, archive, hub, {loop, plant, nullptr}};
  http::Caller who{http::Role::kOperator, "test", 1};

  LabRig() { lab.start(); }
  ~LabRig() {
    plant.open();
    lab.stop();
  }
  std::int64_t spec(const json& body) {
    return lab.create_spec(body, who).at("id").get<std::int64_t>();
  }
  std::int64_t run(std::int64_t spec_id) {
    return lab.start_run({{"spec_id", spec_id}}, who).at("id").get<std::int64_t>();
  }
  storage::RunStatus wait_run(std::int64_t id) {
    EXPECT_TRUE(eventually([&] {
      const auto s = archive.runs().get(id)->status;
      return s != storage::RunStatus::kQueued && s != storage::RunStatus::kRunning;
    }));
    EXPECT_TRUE(eventually([&] { return !lab.views().current_job(); }));
    return archive.runs().get(id)->status;
  }
  std::string state() { return lab.views().table().at("state").get<std::string>(); }
};

TEST(Lab, AnOpenLoopRunPlaysItsDriveAndIsArchived) {
  LabRig r;
  const json spec = open_loop_spec(1.0, 0.2, 5.0);
  const auto run = r.run(r.spec(spec));
  ASSERT_EQ(r.wait_run(run), storage::RunStatus::kCompleted);
  const std::vector<std::string> names{"u"};
  const auto sig = r.archive.runs().get_signals(run, names);
  ASSERT_EQ(sig.size(), 1u);
  const auto& drive = spec["controller"]["drive"]["samples_v"];
  ASSERT_GE(sig[0].samples.size(), drive.size());
  double worst = 0.0;  // a drive file is played as is: no fades, level 0 dB
  for (std::size_t i = 0; i < drive.size(); ++i)
    worst = std::max(worst, std::abs(sig[0].samples[i] - drive[i].get<double>()));
  EXPECT_EQ(worst, 0.0);
  EXPECT_EQ(r.state(), "idle");
  EXPECT_EQ(r.lab.views().table().at("plant"), "simulated");  // the plant's own kind
  // The counter moves when the worker has the job's end, a moment after the archive has it.
  EXPECT_TRUE(eventually([&] {
    return r.lab.views().metrics_text().find(
               "shakelab_jobs_total{type=\"run\",state=\"completed\"} 1") != std::string::npos;
  }));
}

TEST(Lab, ABusyTableRefusesNewJobsAndAbortReturnsItToIdle) {
  LabRig r;
  const auto spec = r.spec(open_loop_spec(1.0, 0.5, 5.0));
  r.plant.close();
  const auto run = r.run(spec);
  r.plant.wait_resets(1);  // the job is on the loop, held before its first cycle
  EXPECT_EQ(r.state(), "running");
  EXPECT_EQ(status_of([&] { r.run(spec); }), 409);
  EXPECT_EQ(status_of([&] { r.lab.start_identification(nullptr, r.who); }), 409);
  EXPECT_EQ(r.archive.runs().count({}), 1);
  EXPECT_EQ(r.archive.identifications().count(), 0);
  r.lab.abort_run(run);
  r.plant.open();
  ASSERT_EQ(r.wait_run(run), storage::RunStatus::kAborted);
  EXPECT_EQ(r.archive.runs().get(run)->abort_reason, "operator");
  EXPECT_EQ(r.state(), "idle");  // an operator abort is no fault
  EXPECT_EQ(status_of([&] { r.lab.abort_run(run); }), 409);
  EXPECT_EQ(r.wait_run(r.run(spec)), storage::RunStatus::kCompleted);
}

TEST(Lab, ATripLeavesTheTableInFaultUntilReset) {
  LabRig r;
  // 5 V moves the fake table at 0.25 m/s: past the 0.14 m stroke limit after 0.56 s.
  const auto far = r.spec(open_loop_spec(5.0, 1.0, 0.0));
  const auto fine = r.spec(open_loop_spec(1.0, 0.1, 5.0));
  const auto run = r.run(far);
  ASSERT_EQ(r.wait_run(run), storage::RunStatus::kAborted);
  EXPECT_EQ(r.archive.runs().get(run)->abort_reason, "stroke");
  const auto t = r.lab.views().table();
  EXPECT_EQ(t.at("state"), "fault");
  EXPECT_EQ(t.at("fault").at("reason"), "stroke");
  EXPECT_EQ(status_of([&] { r.run(fine); }), 409);
  EXPECT_EQ(r.lab.reset_table().at("state"), "idle");
  EXPECT_EQ(status_of([&] { r.lab.reset_table(); }), 409);
  EXPECT_EQ(r.wait_run(r.run(fine)), storage::RunStatus::kCompleted);
}

TEST(Lab, SimulationOptionsOnAPlantWithoutSimulationControlAre409) {
  LabRig r;
  const auto spec = r.spec(open_loop_spec(1.0, 0.1, 5.0));
  const json sim = {{"noise", false}, {"seed", 1}};
  EXPECT_EQ(status_of([&] {
              r.lab.start_run({{"spec_id", spec}, {"simulation", sim}}, r.who);
            }),
            409);
  EXPECT_EQ(status_of([&] { r.lab.start_identification({{"simulation", sim}}, r.who); }), 409);
  EXPECT_EQ(r.archive.runs().count({}), 0);
  EXPECT_EQ(r.archive.identifications().count(), 0);
  EXPECT_EQ(r.state(), "idle");
}

// The telemetry pump rests on an idle loop in fast pacing instead of polling its rings every
// 2 ms (it used to wake 500 times a second), and a queued job or a reset wakes it in time: a
// viewer gets the job's events and frames, and a reset's fault_cleared.
TEST(Lab, ThePumpRestsOnAnIdleLoopAndAJobOrAResetWakesIt) {
  LabRig r;
  auto viewer = std::make_shared<telemetry::testing::FakeClient>(1000.0);
  r.hub.add(viewer);
  auto events = [&](const char* name) {
    int n = 0;
    for (const auto& j : viewer->parsed_messages())
      n += j.value("type", "") == "event" && j.value("event", "") == name;
    return n;
  };
  ASSERT_TRUE(eventually([&] { return r.lab.pump().rests() >= 1; }));
  const auto at_rest = r.lab.pump().rests();
  // 300 ms at rest were 150 polls of old; now at most the one rest after a late wake.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LE(r.lab.pump().rests() - at_rest, 1u);

  ASSERT_EQ(r.wait_run(r.run(r.spec(open_loop_spec(1.0, 0.2, 5.0)))),
            storage::RunStatus::kCompleted);
  EXPECT_TRUE(
      eventually([&] { return events("job_started") == 1 && events("job_finished") == 1; }));
  EXPECT_FALSE(viewer->parsed_frames().empty());

  // A trip leaves the loop in fault with no job: the pump rests, and the reset wakes it.
  ASSERT_EQ(r.wait_run(r.run(r.spec(open_loop_spec(5.0, 1.0, 0.0)))), storage::RunStatus::kAborted);
  const auto after_trip = r.lab.pump().rests();
  ASSERT_TRUE(eventually([&] { return r.lab.pump().rests() > after_trip; }));
  EXPECT_EQ(events("fault_cleared"), 0);
  EXPECT_EQ(r.lab.reset_table().at("state"), "idle");
  EXPECT_TRUE(eventually([&] { return events("fault_cleared") == 1; }, 2.0));
  EXPECT_TRUE(eventually(
      [&] {
        const auto m = viewer->parsed_messages();
        return !m.empty() && m.back().value("type", "") == "state" &&
               m.back().value("state", "") == "idle";
      },
      2.0));
  r.hub.remove(viewer.get());
}

}  // namespace
}  // namespace shakelab::server

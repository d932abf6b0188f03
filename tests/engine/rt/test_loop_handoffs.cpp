// The loop's state machine and handoffs: one job at a time, fault until reset, telemetry
// that drops (and counts) rather than blocks, gains forwarded, pacing rules, stop mid-job.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::kPi;
using testing::ToyPlant;
constexpr double kDt = ToyPlant::kDt;
using namespace std::chrono_literals;

LoopConfig quiet(Pacing p) {
  LoopConfig c;
  c.pacing = p;
  c.sched_priority = 0;
  c.lock_memory = false;
  return c;
}

std::unique_ptr<Job> sine_job(std::uint64_t id, double duration_s, double u_amp = 0.3) {
  auto job = testing::make_job(
      id, static_cast<std::size_t>(std::round(duration_s / kDt)),
      [&](double t) {
        control::Setpoint s;
        s.a_ref_m_s2 = std::sin(2 * kPi * 4.0 * t);
        s.u_ff_v = u_amp * std::sin(2 * kPi * 4.0 * t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->prepare(kDt, ToyPlant::kEndStop);
  return job;
}

std::unique_ptr<Job> wait_finished(Loop& loop) {
  for (int i = 0; i < 20000; ++i) {
    if (auto j = loop.take_finished()) return j;
    std::this_thread::sleep_for(1ms);
  }
  return nullptr;
}

std::vector<LoopEvent> drain(Loop& loop) {
  std::vector<LoopEvent> out;
  LoopEvent e;
  while (loop.events().try_pop(e)) out.push_back(e);
  return out;
}

TEST(LoopHandoffs, SecondStartWhileBusyIsRefusedAndReturned) {
  ToyPlant plant;
  Loop loop(plant, quiet(Pacing::kFast));
  loop.start();
  auto a = sine_job(1, 0.3);
  a->pacing = Pacing::kRealtime;  // keeps the loop busy for 0.3 s of wall clock
  auto b = sine_job(2, 0.1);
  ASSERT_TRUE(loop.submit(a));
  EXPECT_FALSE(a) << "ownership moved to the loop";
  ASSERT_TRUE(loop.submit(b));
  auto first = wait_finished(loop);
  auto second = wait_finished(loop);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->id, 2u);
  EXPECT_EQ(first->status, JobStatus::kRefused);
  EXPECT_EQ(first->cycles_executed, 0u);
  EXPECT_EQ(second->id, 1u);
  EXPECT_EQ(second->status, JobStatus::kCompleted);
  loop.stop();
  const auto ev = drain(loop);
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0].type, LoopEventType::kJobStarted);
  EXPECT_EQ(ev[1].type, LoopEventType::kStartRefused);
  EXPECT_EQ(ev[1].job_id, 2u);
  EXPECT_EQ(ev[2].type, LoopEventType::kJobFinished);
  EXPECT_EQ(ev[2].status, JobStatus::kCompleted);
}

TEST(LoopHandoffs, TripLeavesFaultUntilReset) {
  ToyPlant plant;
  Loop loop(plant, quiet(Pacing::kFast));
  loop.start();
  auto drift = testing::make_job(
      5, 30000,
      [](double) {
        control::Setpoint s;
        s.u_ff_v = 1.0;
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  drift->prepare(kDt, ToyPlant::kEndStop);
  ASSERT_TRUE(loop.submit(drift));
  auto back = wait_finished(loop);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->abort.trip.reason, TripReason::kStroke);
  EXPECT_EQ(loop.state(), LoopState::kFault);

  auto refused = sine_job(6, 0.05);
  ASSERT_TRUE(loop.submit(refused));
  auto r = wait_finished(loop);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, JobStatus::kRefused);
  EXPECT_EQ(loop.state(), LoopState::kFault);

  ASSERT_TRUE(loop.reset_fault());
  for (int i = 0; i < 1000 && loop.state() != LoopState::kIdle; ++i)
    std::this_thread::sleep_for(1ms);
  EXPECT_EQ(loop.state(), LoopState::kIdle);
  auto ok = sine_job(7, 0.05);
  ASSERT_TRUE(loop.submit(ok));
  auto done = wait_finished(loop);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->status, JobStatus::kCompleted);
  loop.stop();

  const auto ev = drain(loop);
  std::vector<LoopEventType> types;
  for (const auto& e : ev) types.push_back(e.type);
  const std::vector<LoopEventType> want = {
      LoopEventType::kJobStarted,   LoopEventType::kInterlockTrip, LoopEventType::kJobFinished,
      LoopEventType::kStartRefused, LoopEventType::kFaultCleared,  LoopEventType::kJobStarted,
      LoopEventType::kJobFinished};
  EXPECT_EQ(types, want);
  EXPECT_EQ(ev[1].reason, TripReason::kStroke);
  EXPECT_DOUBLE_EQ(ev[1].limit, 0.14);
}

TEST(LoopHandoffs, TelemetryDropsAndCountsWhenNobodyReads) {
  ToyPlant plant;
  LoopConfig cfg = quiet(Pacing::kFast);
  cfg.telemetry_capacity = 1024;
  Loop loop(plant, cfg);
  loop.start();
  auto job = sine_job(3, 0.5);  // 5000 cycles
  ASSERT_TRUE(loop.submit(job));
  auto back = wait_finished(loop);
  ASSERT_TRUE(back);
  loop.stop();
  EXPECT_EQ(loop.telemetry_dropped(), 5000u - 1024u);
  // What was kept is the first 1024 samples, equal to the archive's.
  TelemetrySample s;
  std::size_t i = 0;
  while (loop.telemetry().try_pop(s)) {
    ASSERT_LT(i, back->recording.samples);
    EXPECT_EQ(s.job_id, 3u);
    EXPECT_EQ(s.t_s, back->recording.t[i]);
    EXPECT_EQ(s.aref_m_s2, back->recording.aref[i]);
    EXPECT_EQ(s.x_m, back->recording.x[i]);
    EXPECT_EQ(s.u_v, back->recording.u[i]);
    EXPECT_EQ(s.dp_n_s, back->recording.dp[i]);
    EXPECT_EQ(s.phase, CyclePhase::kTracking);
    ++i;
  }
  EXPECT_EQ(i, 1024u);
}

TEST(LoopHandoffs, HardwarePlantRefusesFastPacing) {
  ToyPlant plant;
  plant.set_kind(io::PlantKind::kHardware);
  Loop loop(plant, quiet(Pacing::kFast));
  loop.start();
  auto job = sine_job(8, 0.05);
  ASSERT_TRUE(loop.submit(job));
  auto back = wait_finished(loop);
  loop.stop();
  ASSERT_TRUE(back);
  EXPECT_EQ(back->status, JobStatus::kRefused);
  auto again = sine_job(9, 0.05);
  EXPECT_EQ(run_blocking(plant, *again, quiet(Pacing::kFast)), JobStatus::kRefused);
}

TEST(LoopHandoffs, StopMidJobTakesTheSafePath) {
  ToyPlant plant;
  Loop loop(plant, quiet(Pacing::kRealtime));
  loop.start();
  auto job = sine_job(10, 5.0, 0.5);
  job->limits.abort_fade_s = 0.05;
  ASSERT_TRUE(loop.submit(job));
  std::this_thread::sleep_for(100ms);
  loop.stop();
  EXPECT_FALSE(loop.running());
  auto back = loop.take_finished();
  ASSERT_TRUE(back);
  EXPECT_EQ(back->status, JobStatus::kAborted);
  EXPECT_EQ(back->abort.trip.reason, TripReason::kOperator);
  EXPECT_TRUE(back->abort.settled);
  EXPECT_LT(std::abs(plant.true_v()), 0.01);
}

TEST(LoopHandoffs, OnStartRunsOnTheLoopBeforeTheFirstCycle) {
  ToyPlant plant;
  Loop loop(plant, quiet(Pacing::kFast));
  loop.start();
  auto first = sine_job(11, 0.1);
  ASSERT_TRUE(loop.submit(first));
  ASSERT_TRUE(wait_finished(loop));
  auto second = sine_job(12, 0.1);
  second->on_start = [](io::Plant& p) { p.reset(); };
  ASSERT_TRUE(loop.submit(second));
  auto back = wait_finished(loop);
  loop.stop();
  ASSERT_TRUE(back);
  EXPECT_EQ(back->recording.t[0], 0.0) << "plant time restarted by the hook";
}

TEST(LoopHandoffs, RealtimeIdleKeepsCyclingFastIdleSleeps) {
  ToyPlant rt_plant, fast_plant;
  Loop rt_loop(rt_plant, quiet(Pacing::kRealtime));
  Loop fast_loop(fast_plant, quiet(Pacing::kFast));
  const auto t0 = std::chrono::steady_clock::now();
  rt_loop.start();
  fast_loop.start();
  std::this_thread::sleep_for(200ms);
  const auto rt_cycles = rt_loop.stats().snapshot().cycles;
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Not a timing test: a loaded machine loses cycles (the pacer re-bases rather than
  // catching up), but a paced loop can never run ahead of the clock.
  EXPECT_GT(rt_cycles, 10u);
  EXPECT_LE(static_cast<double>(rt_cycles), elapsed_s / kDt + 1.0) << "never ahead of the clock";
  EXPECT_EQ(fast_loop.stats().snapshot().cycles, 0u) << "fast pacing sleeps while idle";
  EXPECT_GT(rt_loop.plant_time_s(), 0.0);
  TelemetrySample s;
  ASSERT_TRUE(rt_loop.telemetry().try_pop(s));
  EXPECT_EQ(s.job_id, 0u);
  EXPECT_EQ(s.phase, CyclePhase::kIdle);
  rt_loop.stop();
  fast_loop.stop();
}

TEST(LoopHandoffs, UnpreparedJobFails) {
  ToyPlant plant;
  Loop loop(plant, quiet(Pacing::kFast));
  loop.start();
  auto job = testing::make_job(
      13, 100, [](double) { return control::Setpoint{}; },
      std::make_unique<testing::FeedForwardOnly>());
  // no prepare(): no recording buffers
  ASSERT_TRUE(loop.submit(job));
  auto back = wait_finished(loop);
  loop.stop();
  ASSERT_TRUE(back);
  EXPECT_EQ(back->status, JobStatus::kFailed);
  EXPECT_EQ(loop.state(), LoopState::kIdle);
}

}  // namespace
}  // namespace shakelab::rt

// Zero heap allocations in the cycle: the global operator new/delete of this executable are
// replaced by counting versions (tests/engine/counting_new.hpp) and the count is read around
// 10,000+ cycles of a run, through the shared cycle code and through the loop thread.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <thread>

#include "../counting_new.hpp"
#include "engine/rt/job_runner.hpp"
#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::kPi;
using testing::ToyPlant;

std::unique_ptr<Job> sine_run(std::size_t n) {
  auto job = testing::make_job(
      42, n,
      [](double t) {
        control::Setpoint s;
        s.a_ref_m_s2 = 2.0 * std::sin(2 * kPi * 4.0 * t);
        s.u_ff_v = 0.3 * std::sin(2 * kPi * 4.0 * t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->fade_in_s = job->fade_out_s = 0.1;
  job->limits.rms_abort_m_s2 = 100.0;  // exercised, never reached
  job->limits.frozen_cycles = 2000;    // exercised too
  job->prepare(ToyPlant::kDt, ToyPlant::kEndStop);
  return job;
}

TEST(NoAlloc, CounterSeesAnAllocation) {
  // The instrument itself works: otherwise the zero below would prove nothing.
  g_allocations = 0;
  g_counting = true;
  auto* p = new int(3);
  delete p;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 2);
}

TEST(NoAlloc, TenThousandCyclesOfTheSharedCycleCode) {
  ToyPlant plant;
  auto job = sine_run(12000);
  JobRunner runner;
  ASSERT_TRUE(runner.begin(*job, plant));
  SpscRing<TelemetrySample> ring(16384);
  std::atomic<std::uint64_t> dropped{0};
  const TelemetryOut out{&ring, &dropped};
  LoopStats stats;
  g_allocations = 0;
  g_counting = true;
  int cycles = 0;
  for (; cycles < 10000; ++cycles) {
    const auto t0 = Pacer::now_ns();
    const CycleReport r = runner.step(plant, 0, out);
    stats.record_cycle(static_cast<double>(Pacer::now_ns() - t0) * 1e-9, -1.0, false);
    if (r.finished) break;
  }
  g_counting = false;
  EXPECT_EQ(cycles, 10000);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(ring.size_approx(), 10000u);
}

// Every stop path: the planner and the fade of a reference (operator abort), the drive cut
// and the pressure substitute (a lost accelerometer), the position-blind stop and the null
// ramp (a lost displacement).
void stop_path_allocates_nothing(bool with_reference, bool nan_accel, bool nan_x) {
  ToyPlant toy;
  testing::FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.nan_accel = nan_accel;
  f.nan_x = nan_x;
  testing::FaultInjectingPlant plant(toy, f);
  auto job = sine_run(12000);
  job->has_reference_motion = with_reference;
  job->prepare(ToyPlant::kDt, ToyPlant::kEndStop);
  JobRunner runner;
  ASSERT_TRUE(runner.begin(*job, plant));
  g_allocations = 0;
  g_counting = true;
  CycleReport r;
  for (int i = 0; i < 3000; ++i) r = runner.step(plant, 0, {});
  runner.request_abort();
  int cycles = 0;
  while (!(r = runner.step(plant, 0, {})).finished && cycles < 100000) ++cycles;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(job->status, JobStatus::kAborted);
  EXPECT_GT(cycles, 1000) << "a stop ran";
  if (with_reference && !nan_accel && !nan_x) {
    EXPECT_GT(cycles, 5000) << "the reference's fade (0.5 s) ran";
  }
}

TEST(NoAlloc, TheStopPathsAllocateNothingEither) {
  stop_path_allocates_nothing(true, false, false);
  stop_path_allocates_nothing(false, false, false);
  stop_path_allocates_nothing(false, true, false);
  stop_path_allocates_nothing(false, false, true);
}

// Through the loop thread, in both pacings: from submit() to the job coming back. The test
// thread only polls atomics and sleeps meanwhile.
void loop_run_allocates_nothing(Pacing pacing, std::size_t n) {
  ToyPlant plant;
  LoopConfig cfg;
  cfg.pacing = pacing;
  cfg.sched_priority = 0;
  cfg.lock_memory = false;
  cfg.idle_telemetry = false;
  Loop loop(plant, cfg);
  loop.start();
  auto job = sine_run(n);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // thread up and idle
  g_allocations = 0;
  g_counting = true;
  ASSERT_TRUE(loop.submit(job));
  Job* done = nullptr;
  std::unique_ptr<Job> back;
  while (!(back = loop.take_finished())) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  g_counting = false;
  done = back.get();
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(done->status, JobStatus::kCompleted);
  EXPECT_EQ(done->samples_executed, n);
  loop.stop();
}

TEST(NoAlloc, TenThousandCyclesOnTheLoopThreadFastPacing) {
  loop_run_allocates_nothing(Pacing::kFast, 10000);
}

TEST(NoAlloc, RealtimePacingAllocatesNothing) {
  loop_run_allocates_nothing(Pacing::kRealtime, 3000);  // 0.3 s of wall clock
}

}  // namespace
}  // namespace shakelab::rt

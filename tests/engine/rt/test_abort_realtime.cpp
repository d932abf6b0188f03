// An operator abort during a realtime-paced job on the loop thread: the drive is faded out
// within the configured time (in simulated time), the table comes to rest, and the loop
// returns to idle (an operator abort is not a fault).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "engine/jobs/run_metrics.hpp"
#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::kPi;
using testing::ToyPlant;
constexpr double kDt = ToyPlant::kDt;

std::vector<LoopEvent> drain(Loop& loop) {
  std::vector<LoopEvent> out;
  LoopEvent e;
  while (loop.events().try_pop(e)) out.push_back(e);
  return out;
}

enum class Kind { kFeedForwardWithReference, kOpenLoopRecord, kDisplacementLoop };

void abort_realtime_job(Kind kind) {
  const bool has_tvc = kind == Kind::kDisplacementLoop;
  ToyPlant plant;
  LoopConfig cfg;
  cfg.pacing = Pacing::kFast;  // the job asks for realtime itself
  cfg.sched_priority = 0;
  cfg.lock_memory = false;
  Loop loop(plant, cfg);
  loop.start();

  const double fade_s = 0.2;
  auto job = testing::make_job(
      9, 20000,  // 2 s
      [has_tvc](double t) {
        // The displacement loop follows a 4 m/s^2 sine; the feed-forward kinds play 0.4 V,
        // whose motion (the valve's 0.226 (m/s)/V, lag neglected) is their reference.
        const double w = 2 * kPi * 3.0;
        const double amp = has_tvc ? 4.0 : 0.226 * 0.4 * w;
        control::Setpoint s;
        s.a_ref_m_s2 = has_tvc ? amp * std::sin(w * t) : amp * std::cos(w * t);
        s.v_ref_m_s = has_tvc ? -amp / w * std::cos(w * t) : amp / w * std::sin(w * t);
        s.d_ref_m = has_tvc ? -amp / (w * w) * std::sin(w * t) : -amp / (w * w) * std::cos(w * t);
        s.u_ff_v = has_tvc ? 0.0 : 0.4 * std::sin(w * t);
        return s;
      },
      has_tvc ? std::unique_ptr<control::CycleController>(new testing::DisplacementPd())
              : std::unique_ptr<control::CycleController>(new testing::FeedForwardOnly()));
  job->has_reference_motion = kind != Kind::kOpenLoopRecord;
  job->pacing = Pacing::kRealtime;
  job->fade_in_s = 0.05;
  job->limits.abort_fade_s = fade_s;
  job->prepare(kDt, ToyPlant::kEndStop);
  const auto setpoints = job->setpoints;
  ASSERT_TRUE(loop.submit(job));

  // Let it run ~0.3 s of plant time (by progress, not a wall-clock sleep: a loaded machine
  // starts the thread late), check the published state, then abort well before its end.
  for (int i = 0; i < 20000 && loop.progress() < 0.15; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(loop.state(), LoopState::kRunning);
  EXPECT_EQ(loop.current_job_id(), 9u);
  EXPECT_GE(loop.progress(), 0.15);
  EXPECT_LT(loop.progress(), 0.6);
  ASSERT_TRUE(loop.abort());
  std::unique_ptr<Job> back;
  for (int i = 0; i < 10000 && !back; ++i) {
    back = loop.take_finished();
    if (!back) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(back);
  EXPECT_EQ(loop.state(), LoopState::kIdle) << "an operator abort is not a fault";
  loop.stop();  // the toy plant's truth may be read only once the loop thread is gone

  EXPECT_EQ(back->status, JobStatus::kAborted);
  EXPECT_EQ(back->abort.trip.reason, TripReason::kOperator);
  EXPECT_TRUE(back->abort.settled);
  const Recording& r = back->recording;
  const std::size_t k0 = back->abort.at_sample;  // the trip cycle (gain 1)
  ASSERT_LT(k0 + 1, r.samples);
  if (kind == Kind::kOpenLoopRecord) {
    // A drive with no reference motion is cut: the stop alone brings the table to rest.
    EXPECT_EQ(back->abort.mode, StopMode::kDriveCut);
    for (std::size_t i = k0; i < r.samples; ++i) ASSERT_EQ(r.aref[i], 0.0) << i;
  } else {
    EXPECT_EQ(back->abort.mode, StopMode::kWithReference);
    // Fade shape: the recorded reference is the setpoint times 0.5*(1 + cos(pi*k/N)).
    const std::size_t n_fade = static_cast<std::size_t>(std::round(fade_s / kDt));
    for (std::size_t k = 0; k < n_fade; ++k) {
      const double g = 0.5 * (1 + std::cos(kPi * static_cast<double>(k) / n_fade));
      const double want = setpoints[k0 + k].a_ref_m_s2 * back->envelope(k0 + k, kDt) * g;
      ASSERT_NEAR(r.aref[k0 + k], want, 1e-9) << k;
    }
    // Faded out within the configured time, in simulated time: nothing after t_abort + fade.
    double last_drive_t = back->abort.t_s;
    for (std::size_t i = k0; i < r.samples; ++i) {
      if (r.aref[i] != 0.0) last_drive_t = r.t[i];
    }
    EXPECT_LE(last_drive_t - back->abort.t_s, fade_s + 1e-9);
    EXPECT_GT(last_drive_t - back->abort.t_s, fade_s - 2 * kDt);
  }
  // What the stop itself added to the (faded) reference stayed inside its limit, measured
  // and true, without saturating the valve.
  const auto stop = jobs::stop_metrics(*back, kDt);
  ASSERT_TRUE(stop.has_value());
  std::printf("operator abort: plan %.2f m/s^2, stop accel %.2f measured %.2f true, peak |a| "
              "%.2f, saturated %.4f s, %.3f s, final x %+.5f m\n",
              stop->planned_decel_m_s2, stop->peak_stop_accel_m_s2,
              stop->peak_stop_accel_true_m_s2.value_or(NAN), stop->peak_accel_m_s2,
              stop->valve_saturated_s, stop->duration_s, stop->final_displacement_m);
  EXPECT_LE(stop->peak_stop_accel_m_s2, back->limits.stop_accel_limit_m_s2);
  ASSERT_TRUE(stop->peak_stop_accel_true_m_s2.has_value());
  EXPECT_LE(*stop->peak_stop_accel_true_m_s2, back->limits.stop_accel_limit_m_s2);
  EXPECT_EQ(stop->valve_saturated_s, 0.0);
  // And the table came to rest at centre without touching an end stop.
  EXPECT_LT(std::abs(plant.true_v()), 0.01);
  EXPECT_LT(std::abs(plant.true_x()), 3e-3);
  EXPECT_FALSE(plant.hit_end_stop());
  EXPECT_LT(std::abs(r.x[r.samples - 1]), back->stop.rest_displacement_m);

  const auto events = drain(loop);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].type, LoopEventType::kJobStarted);
  EXPECT_EQ(events[1].type, LoopEventType::kInterlockTrip);
  EXPECT_EQ(events[1].reason, TripReason::kOperator);
  EXPECT_EQ(events[2].type, LoopEventType::kJobFinished);
  EXPECT_EQ(events[2].status, JobStatus::kAborted);
  EXPECT_EQ(events[2].job_id, 9u);
  // It was paced: about 1 cycle per 100 us of wall clock.
  EXPECT_GT(loop.stats().snapshot().paced_cycles, 3000u);
}

TEST(AbortRealtime, FeedForwardJobFadesItsReferenceWhileTheStopActs) {
  abort_realtime_job(Kind::kFeedForwardWithReference);
}
TEST(AbortRealtime, OpenLoopRecordIsCutAndStopped) { abort_realtime_job(Kind::kOpenLoopRecord); }
TEST(AbortRealtime, DisplacementLoopJobFadesItsReferences) {
  abort_realtime_job(Kind::kDisplacementLoop);
}

}  // namespace
}  // namespace shakelab::rt

// Each interlock trips on a job or a fault-injecting plant built to trip it, and the table
// ends at rest inside its limits, the job aborted with its reason recorded.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::FaultInjectingPlant;
using testing::kPi;
using testing::ToyPlant;
constexpr double kDt = ToyPlant::kDt;

LoopConfig fast() {
  LoopConfig c;
  c.pacing = Pacing::kFast;
  return c;
}

template <typename F>
std::unique_ptr<Job> open_loop(double duration_s, F u_of_t) {
  return testing::make_job(
      1, static_cast<std::size_t>(duration_s / kDt),
      [&](double t) {
        control::Setpoint s;
        s.u_ff_v = u_of_t(t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
}

// The common end of every trip: aborted for `reason`, stopped well before the job's end, the
// true table never at an end stop, at rest, and (except after a sensor trip, which locks
// the table where it is) back at centre.
void expect_safe_stop(const ToyPlant& plant, const Job& job, TripReason reason,
                      bool centred = true) {
  EXPECT_EQ(job.status, JobStatus::kAborted);
  EXPECT_EQ(job.abort.trip.reason, reason) << to_string(job.abort.trip.reason);
  EXPECT_LT(job.samples_executed, job.setpoints.size());
  EXPECT_EQ(job.abort.at_sample + 1, job.samples_executed);
  EXPECT_NEAR(job.abort.t_s, (job.samples_executed - 1) * kDt, 1e-9);
  EXPECT_TRUE(job.abort.settled);
  EXPECT_FALSE(plant.hit_end_stop());
  EXPECT_LT(plant.max_abs_x(), ToyPlant::kEndStop);
  EXPECT_LT(std::abs(plant.true_v()), 0.01) << "at rest";
  EXPECT_LT(std::abs(plant.true_x()), job.limits.stroke_limit_m);
  if (centred) {
    EXPECT_LT(std::abs(plant.true_x()), 3e-3) << "back at centre";
  }
  // The recording covers the settle phase and its command ends at (or near) null.
  EXPECT_GT(job.recording.samples, job.samples_executed);
  EXPECT_EQ(job.recording.samples, job.cycles_executed);
  EXPECT_LT(std::abs(job.recording.u[job.recording.samples - 1]), 0.1);
}

TEST(InterlockTrip, StrokeOnAnOpenLoopDrift) {
  // 1 V held: ~0.23 m/s towards the end stop; the trip at 0.14 m must stop it before 0.150 m.
  auto job = open_loop(3.0, [](double) { return 1.0; });
  job->fade_in_s = 0.05;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kStroke);
  EXPECT_GT(job->abort.trip.value, 0.14);
  EXPECT_DOUBLE_EQ(job->abort.trip.limit, 0.14);
}

TEST(InterlockTrip, StrokeWithADisplacementLoopFadingItsReference) {
  // A controller closing a displacement loop (has_tvc) following a reference to 0.12 m, with
  // the job's stroke limit at 0.10 m: after the trip the faded reference alone brings the
  // table back (references are validated inside the end stops before a job exists), then
  // the centering phase settles it.
  auto job = testing::make_job(
      2, 30000,
      [](double t) {
        control::Setpoint s;
        s.d_ref_m = 0.12 * std::min(t / 1.2, 1.0);
        s.v_ref_m_s = t < 1.2 ? 0.1 : 0.0;
        return s;
      },
      std::make_unique<testing::DisplacementPd>());
  job->has_tvc = true;
  job->limits.stroke_limit_m = 0.10;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kStroke);
  EXPECT_LT(plant.max_abs_x(), 0.13);
}

TEST(InterlockTrip, Velocity) {
  // 6 V at 2 Hz (cosine, so that the displacement is centred): about 1.3 m/s peak within
  // +/-0.11 m of stroke; the fade-in keeps the chamber pressures inside their limits.
  auto job = open_loop(2.0, [](double t) { return 6.0 * std::cos(2 * kPi * 2.0 * t); });
  job->fade_in_s = 0.1;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kVelocity);
  EXPECT_GT(std::abs(job->abort.trip.value), 1.2);
}

TEST(InterlockTrip, PressureFromAFaultyTransducer) {
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.p1_offset_pa = 2e7;  // P1 reads ~34 MPa > 30 MPa
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, *job, fast());
  expect_safe_stop(toy, *job, TripReason::kPressure);
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kP1);
  EXPECT_NEAR(job->abort.t_s, 0.3, 1.5 * kDt);
}

TEST(InterlockTrip, SaturationOfTheValveCommand) {
  // +/-12 V at 200 Hz: saturated all the time, yet the spool barely follows.
  auto job =
      open_loop(1.0, [](double t) { return std::sin(2 * kPi * 200.0 * t) >= 0 ? 12.0 : -12.0; });
  job->limits.saturation_time_s = 0.05;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kSaturation);
  EXPECT_NEAR(job->abort.t_s, 0.05, 1.5 * kDt) << "on the first cycle beyond 50 ms";
  for (std::size_t i = 0; i < job->recording.samples; ++i) {
    ASSERT_LE(std::abs(job->recording.u[i]), 10.0) << "the written command is clamped";
  }
}

TEST(InterlockTrip, RmsErrorAboveTheSpecThreshold) {
  // A reference the controller ignores: error RMS 5/sqrt(2) = 3.5 against an abort at 2.
  auto job = testing::make_job(
      3, 20000,
      [](double t) {
        control::Setpoint s;
        s.a_ref_m_s2 = 5.0 * std::sin(2 * kPi * 5.0 * t);
        s.u_ff_v = 0.2 * std::sin(2 * kPi * 5.0 * t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->limits.rms_abort_m_s2 = 2.0;
  job->limits.rms_window_s = 0.5;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kRmsError);
  EXPECT_GT(job->abort.trip.value, 2.0);
  EXPECT_DOUBLE_EQ(job->abort.trip.limit, 2.0);
  // Mean square of the error grows at about 12.5 (m/s^2)^2 per second of window filled:
  // 0.5 s * 4 / 12.5 = 0.16 s.
  EXPECT_NEAR(job->abort.t_s, 0.16, 0.02);
}

TEST(InterlockTrip, NanAccelerationLocksTheValveAtNull) {
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.nan_accel = true;
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, *job, fast());
  expect_safe_stop(toy, *job, TripReason::kSensor, /*centred=*/false);
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kAcceleration);
  EXPECT_TRUE(std::isnan(job->abort.trip.value));
  // The valve was ramped to null within the configured ramp, then the job ended.
  const double ramp_cycles = job->settle.sensor_null_ramp_s / kDt;
  EXPECT_NEAR(static_cast<double>(job->cycles_executed - job->samples_executed), ramp_cycles, 2);
  EXPECT_EQ(job->recording.u[job->recording.samples - 1], 0.0) << "exactly null at the end";
  // The table travelled only the ramp's worth after the trip.
  EXPECT_LT(toy.max_abs_x(), 0.05);
}

TEST(InterlockTrip, FrozenDisplacementSignal) {
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->limits.frozen_cycles = 500;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.freeze_x = true;
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, *job, fast());
  expect_safe_stop(toy, *job, TripReason::kSensor, /*centred=*/false);
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kDisplacement);
  EXPECT_EQ(job->recording.u[job->recording.samples - 1], 0.0) << "exactly null at the end";
  // The first frozen reading is at 0.3 s; the 500th identical reading 499 cycles later.
  EXPECT_NEAR(job->abort.t_s, 0.3 + 499 * kDt, 1.5 * kDt);
}

TEST(InterlockTrip, DeadlineLostUnderRealtimePacing) {
  // advance() sleeps 300 us between 0.05 s and 0.10 s of plant time: every cycle of that
  // stretch overruns its 100 us period; the 21st consecutive overrun trips.
  auto job = open_loop(0.3, [](double t) { return 0.3 * std::sin(2 * kPi * 5.0 * t); });
  job->limits.deadline_miss_cycles = 20;
  job->limits.abort_fade_s = 0.05;
  job->pacing = Pacing::kRealtime;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.05;
  f.until_s = 0.10;
  f.sleep_s = 300e-6;
  FaultInjectingPlant plant(toy, f);
  LoopStats stats;
  run_blocking(plant, *job, fast(), nullptr, &stats);
  expect_safe_stop(toy, *job, TripReason::kDeadline);
  EXPECT_EQ(job->abort.trip.value, 21.0);
  EXPECT_NEAR(job->abort.t_s, 0.05 + 21 * kDt, 3 * kDt);
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_GE(s.overruns, 21u);
  EXPECT_GE(s.longest_overrun_burst, 21u);
  EXPECT_EQ(s.paced_cycles, s.cycles);
}

}  // namespace
}  // namespace shakelab::rt

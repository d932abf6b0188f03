// Each interlock trips on a job or a fault-injecting plant built to trip it, and the planned
// stop that follows is judged by what the table felt, read from the recording: the stop's peak
// acceleration, measured and true, against interlocks.stop_accel_limit_m_s2, the time the
// valve sat at its limit, the end stops never reached, the table at rest (and back at centre
// unless its displacement could not be trusted). Each test prints the stop's figures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/jobs/run_metrics.hpp"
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

jobs::StopMetrics stop_figures(const Job& job, const char* name) {
  const auto s = jobs::stop_metrics(job, kDt);
  if (!s) {
    ADD_FAILURE() << name << ": no stop";
    return {};
  }
  std::printf(
      "%-22s %-10s mode %-15s plan %5.2f m/s^2 (%s) | stop accel %5.2f measured, %5.2f true "
      "(peak |a| %5.2f) | valve saturated %.4f s | %.3f s | final x %+.5f m\n",
      name, to_string(job.abort.trip.reason), to_string(job.abort.mode), s->planned_decel_m_s2,
      to_string(s->fit), s->peak_stop_accel_m_s2, s->peak_stop_accel_true_m_s2.value_or(NAN),
      s->peak_accel_true_m_s2.value_or(NAN), s->valve_saturated_s, s->duration_s,
      s->final_displacement_m);
  return *s;
}

// The common end of every trip: aborted for `reason`, stopped well before the job's end, the
// stop inside its acceleration limit (measured and true) without saturating the valve, the
// true table never at an end stop, at rest, and (unless the displacement was lost) centred.
void expect_safe_stop(const ToyPlant& plant, const Job& job, TripReason reason, const char* name,
                      bool centred = true) {
  EXPECT_EQ(job.status, JobStatus::kAborted);
  EXPECT_EQ(job.abort.trip.reason, reason) << to_string(job.abort.trip.reason);
  EXPECT_LT(job.samples_executed, job.setpoints.size());
  EXPECT_EQ(job.abort.at_sample + 1, job.samples_executed);
  EXPECT_NEAR(job.abort.t_s, (job.samples_executed - 1) * kDt, 1e-9);
  EXPECT_TRUE(job.abort.settled);
  EXPECT_FALSE(plant.hit_end_stop());
  EXPECT_LT(plant.max_abs_x(), ToyPlant::kEndStop - job.limits.stop_margin_m);
  EXPECT_LT(std::abs(plant.true_v()), 0.01) << "at rest";
  EXPECT_LT(std::abs(plant.true_x()), job.limits.stroke_limit_m);
  if (centred) {
    EXPECT_LT(std::abs(plant.true_x()), 3e-3) << "back at centre";
  }
  EXPECT_GT(job.recording.samples, job.samples_executed);
  EXPECT_EQ(job.recording.samples, job.cycles_executed);
  EXPECT_LT(std::abs(job.recording.u[job.recording.samples - 1]), 0.1);

  const jobs::StopMetrics s = stop_figures(job, name);
  const double limit = job.limits.stop_accel_limit_m_s2;
  EXPECT_FALSE(s.above_limit) << to_string(s.fit);
  EXPECT_LE(s.planned_decel_m_s2, limit);
  if (!std::isnan(s.peak_stop_accel_m_s2)) {  // NaN: the accelerometer itself was lost
    EXPECT_LE(s.peak_stop_accel_m_s2, limit) << "measured";
  }
  ASSERT_TRUE(s.peak_stop_accel_true_m_s2.has_value());
  EXPECT_LE(*s.peak_stop_accel_true_m_s2, limit) << "true";
  EXPECT_EQ(s.valve_saturated_s, 0.0);
}

TEST(InterlockTrip, StrokeOnAnOpenLoopDriftTowardsThePlusEnd) {
  // 1 V held: ~0.23 m/s towards the end stop. The braking curve trips where a stop at half
  // the limit would end at 0.14 m, and the stop ends there.
  auto job = open_loop(3.0, [](double) { return 1.0; });
  job->fade_in_s = 0.05;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kStroke, "stroke, +0.23 m/s");
  EXPECT_GT(job->abort.trip.value, 0.14) << "where it would have stopped";
  EXPECT_LT(job->recording.x[job->abort.at_sample], 0.14) << "tripped before the limit";
  EXPECT_DOUBLE_EQ(job->abort.trip.limit, 0.14);
  EXPECT_EQ(job->abort.fit, StopFit::kPreferred);
  EXPECT_LT(plant.max_abs_x(), 0.1405);
}

TEST(InterlockTrip, StrokeAtHighVelocityTowardsTheMinusEnd) {
  // -2.5 V: 0.56 m/s towards -0.15 m.
  auto job = open_loop(2.0, [](double) { return -2.5; });
  job->fade_in_s = 0.05;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kStroke, "stroke, -0.56 m/s");
  EXPECT_LT(job->abort.trip.value, -0.14);
  EXPECT_GT(plant.true_v(), -0.01);
}

TEST(InterlockTrip, NearTheEndStopAtHighVelocityPhysicsLeavesNoChoice) {
  // At rest 15 mm from the stroke limit, the valve is thrown wide open (a hard-over command):
  // the table leaps outwards at the hydraulics' full force. The braking curve trips within a
  // few cycles, but by the time the spool answers there is no room left to stop at 5 m/s^2.
  // The plan goes above the limit, says so, and keeps the table off the end stop.
  auto job = open_loop(1.0, [](double) { return 10.0; });
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  plant.set_state(0.125, 0.0);
  run_blocking(plant, *job, fast());
  EXPECT_EQ(job->abort.trip.reason, TripReason::kStroke);
  const jobs::StopMetrics s = stop_figures(*job, "stroke, no choice");
  const Recording& r = job->recording;
  double hard_over_peak = 0.0;  // what the hard-over itself did, up to the trip
  for (std::size_t i = 0; i <= job->abort.at_sample; ++i) {
    hard_over_peak = std::max(hard_over_peak, std::abs(r.a_true[i]));
  }
  std::printf("  the hard-over reached %.2f m/s^2 before the trip\n", hard_over_peak);
  EXPECT_TRUE(s.above_limit) << "the run says so";
  EXPECT_GT(s.planned_decel_m_s2, job->limits.stop_accel_limit_m_s2);
  EXPECT_LT(s.planned_decel_m_s2, job->limits.stop_accel_max_m_s2);
  EXPECT_FALSE(plant.hit_end_stop());
  EXPECT_LT(plant.max_abs_x(), ToyPlant::kEndStop - 0.005) << "clear of the cushion";
  EXPECT_TRUE(job->abort.settled);
  EXPECT_LT(std::abs(plant.true_x()), 3e-3);
}

TEST(InterlockTrip, StrokeWithAReferenceFadedThroughTheJobsOwnController) {
  // A controller closing a displacement loop (a TVC's stand-in) following a smooth reference
  // towards 0.12 m, with the job's stroke limit at 0.10 m: the stop plans the drift around
  // the reference, which the controller keeps playing, faded.
  const double T = 2.4;
  auto job = testing::make_job(
      2, 30000,
      [&](double t) {
        control::Setpoint s;
        const double w = kPi / T, tt = std::min(t, T);
        s.d_ref_m = 0.06 * (1 - std::cos(w * tt));
        s.v_ref_m_s = t < T ? 0.06 * w * std::sin(w * tt) : 0.0;
        s.a_ref_m_s2 = t < T ? 0.06 * w * w * std::cos(w * tt) : 0.0;
        s.u_ff_v = s.v_ref_m_s / 0.226;
        return s;
      },
      std::make_unique<testing::DisplacementPd>());
  job->has_reference_motion = true;
  job->limits.stroke_limit_m = 0.10;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kStroke, "stroke, with reference");
  EXPECT_EQ(job->abort.mode, StopMode::kWithReference);
  // The reference itself heads past the stroke limit (to 0.12 m): its faded remainder cannot
  // stay inside 0.10 m, so the plan keeps room below the hard bound for it.
  EXPECT_EQ(job->abort.fit, StopFit::kHard);
  double lo = 0, hi = 0;
  job->reference_excursion(job->abort.at_sample, 5000, lo, hi);
  EXPECT_LT(plant.max_abs_x(), 0.1442);
  EXPECT_LT(plant.max_abs_x(), hi + 0.005) << "the faded reference's reach, and little more";
}

TEST(InterlockTrip, Velocity) {
  // A 1.3 Hz cosine drive of 0.65 m/s amplitude against a 0.6 m/s limit: the trip comes near
  // the middle of the stroke, where a stop at half the limit still fits.
  auto job = open_loop(2.0, [](double t) { return 0.65 / 0.226 * std::cos(2 * kPi * 1.3 * t); });
  job->fade_in_s = 0.1;
  job->limits.velocity_limit_m_s = 0.6;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kVelocity, "velocity 0.6 m/s");
  EXPECT_GT(std::abs(job->abort.trip.value), 0.6);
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
  expect_safe_stop(toy, *job, TripReason::kPressure, "pressure (transducer)");
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kP1);
  EXPECT_EQ(job->abort.mode, StopMode::kDriveCut) << "pressures no longer trusted";
  EXPECT_NEAR(job->abort.t_s, 0.3, 1.5 * kDt);
}

TEST(InterlockTrip, SaturationOfTheValveCommand) {
  // +/-12 V at 2.5 kHz: saturated all the time, yet the spool and the table barely follow.
  auto job = open_loop(1.0, [](double t) {
    return (std::lround(t / kDt) / 2) % 2 == 0 ? 12.0 : -12.0;  // 2.5 kHz: 2 cycles up, 2 down
  });
  job->limits.saturation_time_s = 0.05;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kSaturation, "saturation");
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
  expect_safe_stop(plant, *job, TripReason::kRmsError, "rms error");
  EXPECT_GT(job->abort.trip.value, 2.0);
  EXPECT_DOUBLE_EQ(job->abort.trip.limit, 2.0);
  // Mean square of the error grows at about 12.5 (m/s^2)^2 per second of window filled:
  // 0.5 s * 4 / 12.5 = 0.16 s.
  EXPECT_NEAR(job->abort.t_s, 0.16, 0.02);
}

TEST(InterlockTrip, NanAccelerationStopsOnThePressuresAndCentres) {
  // The accelerometer is gone: the chamber pressures stand in for it (a = Aw dP / M), so the
  // stop is still planned and the table still centred.
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.nan_accel = true;
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, *job, fast());
  expect_safe_stop(toy, *job, TripReason::kSensor, "a lost (NaN)");
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kAcceleration);
  EXPECT_TRUE(std::isnan(job->abort.trip.value));
  EXPECT_EQ(job->abort.mode, StopMode::kNoAcceleration);
}

TEST(InterlockTrip, FrozenAccelerationStopsOnThePressures) {
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->limits.frozen_cycles = 500;
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.freeze_a = true;
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, *job, fast());
  expect_safe_stop(toy, *job, TripReason::kSensor, "a frozen");
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kAcceleration);
  EXPECT_EQ(job->abort.mode, StopMode::kNoAcceleration);
}

// Without a displacement there is nothing to centre on: the velocity is stopped on the
// accelerometer alone, then the valve goes to null and the table stays where it is.
void expect_null_at_the_end(const Job& job) {
  EXPECT_EQ(job.abort.mode, StopMode::kNoPosition);
  EXPECT_EQ(job.abort.fit, StopFit::kPositionBlind);
  EXPECT_EQ(job.recording.u[job.recording.samples - 1], 0.0) << "exactly null at the end";
}

TEST(InterlockTrip, NanDisplacementStopsOnTheAccelerometerThenNulls) {
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  FaultInjectingPlant::Faults f;
  f.after_s = 0.3;
  f.nan_x = true;
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, *job, fast());
  expect_safe_stop(toy, *job, TripReason::kSensor, "x lost (NaN)", /*centred=*/false);
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kDisplacement);
  expect_null_at_the_end(*job);
  EXPECT_LT(toy.max_abs_x(), 0.05) << "travelled only the stop's worth after the trip";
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
  expect_safe_stop(toy, *job, TripReason::kSensor, "x frozen", /*centred=*/false);
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kDisplacement);
  expect_null_at_the_end(*job);
  // The first frozen reading is at 0.3 s; the 500th identical reading 499 cycles later.
  EXPECT_NEAR(job->abort.t_s, 0.3 + 499 * kDt, 1.5 * kDt);
}

/// Runs `job` on `toy` with both motion sensors (x and a) reading NaN from `after_s` on.
void run_losing_both_motion_sensors(ToyPlant& toy, Job& job, double after_s) {
  FaultInjectingPlant::Faults f;
  f.after_s = after_s;
  f.nan_x = f.nan_accel = true;
  FaultInjectingPlant plant(toy, f);
  run_blocking(plant, job, fast());
}

TEST(InterlockTrip, BothMotionSensorsLostRampsTheValveToNull) {
  auto job = open_loop(2.0, [](double t) { return 0.5 * std::sin(2 * kPi * 2.0 * t); });
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant toy;
  run_losing_both_motion_sensors(toy, *job, 0.3);
  expect_safe_stop(toy, *job, TripReason::kSensor, "x and a lost", /*centred=*/false);
  EXPECT_EQ(job->abort.mode, StopMode::kNull);
  const double ramp_cycles = job->stop.sensor_null_ramp_s / kDt;
  EXPECT_NEAR(static_cast<double>(job->cycles_executed - job->samples_executed), ramp_cycles, 2);
  EXPECT_EQ(job->recording.u[job->recording.samples - 1], 0.0);
}

TEST(InterlockTrip, ANullStopRampsFromWhereTheSpoolIsNotFromATransientCommand) {
  // The last 0.5 ms before both motion sensors fail, the command is a 1.5 V transient (as a
  // one-step spool inversion gives on the first reading after a gap of the I/O link); the
  // spool, 10 ms behind it, has moved 5 % of the way. A ramp from 1.5 V would first drive the
  // table to Kq * 1.5 V = 0.34 m/s; from the spool's place the flow has no step.
  auto job = open_loop(
      2.0, [](double t) { return t >= 0.2995 ? 1.5 : 0.3 * std::sin(2 * kPi * 2.0 * t); });
  job->prepare(kDt, ToyPlant::kEndStop);
  job->stop_model.spool_time_constant_s = ToyPlant::kTau;
  ToyPlant toy;
  run_losing_both_motion_sensors(toy, *job, 0.3);
  // What the specimen felt (the toy's undamped oil column rings on after the valve is at null,
  // so "at rest" is not asked here): from 1.5 V the stop hit 23 m/s^2.
  EXPECT_EQ(job->abort.trip.reason, TripReason::kSensor);
  ASSERT_EQ(job->abort.mode, StopMode::kNull);
  EXPECT_TRUE(job->abort.settled);
  EXPECT_FALSE(toy.hit_end_stop());
  const jobs::StopMetrics s = stop_figures(*job, "transient, then null");
  ASSERT_TRUE(s.peak_stop_accel_true_m_s2.has_value());
  EXPECT_LE(*s.peak_stop_accel_true_m_s2, job->limits.stop_accel_limit_m_s2);
  EXPECT_LE(s.planned_decel_m_s2, job->limits.stop_accel_limit_m_s2);
  EXPECT_EQ(s.valve_saturated_s, 0.0);
  // Independently: the commands written up to the trip through the spool's lag.
  const auto& u = job->recording.u;
  const std::size_t k0 = job->samples_executed;  // the first cycle of the null ramp
  const double e = std::exp(-kDt / ToyPlant::kTau);
  double spool_v = 0.0;
  for (std::size_t i = 0; i + 1 < k0; ++i) spool_v = e * spool_v + (1.0 - e) * u[i];
  EXPECT_NEAR(u[k0 - 2], 1.5, 1e-12) << "the transient was written";
  EXPECT_LT(std::abs(spool_v), 0.2);
  EXPECT_NEAR(u[k0], spool_v, 0.01 * std::abs(spool_v)) << "the ramp's first command";
  EXPECT_LE(std::abs(u[k0 + 1]), std::abs(u[k0]));
}

TEST(InterlockTrip, NonFiniteControllerOutputCutsTheDrive) {
  struct NanAfter : control::CycleController {
    void reset() noexcept override { n = 0; }
    double update(const io::Measurements&, double, const control::Setpoint& sp) noexcept override {
      return ++n > 3000 ? std::nan("") : sp.u_ff_v;
    }
    int n = 0;
  };
  auto job = testing::make_job(
      4, 20000,
      [](double t) {
        control::Setpoint s;
        s.u_ff_v = 0.5 * std::sin(2 * kPi * 2.0 * t);
        return s;
      },
      std::make_unique<NanAfter>());
  job->prepare(kDt, ToyPlant::kEndStop);
  ToyPlant plant;
  run_blocking(plant, *job, fast());
  expect_safe_stop(plant, *job, TripReason::kSensor, "controller NaN");
  EXPECT_EQ(job->abort.trip.channel, SensorChannel::kValveCmd);
  EXPECT_EQ(job->abort.mode, StopMode::kDriveCut);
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
  expect_safe_stop(toy, *job, TripReason::kDeadline, "deadline");
  EXPECT_EQ(job->abort.trip.value, 21.0);
  EXPECT_NEAR(job->abort.t_s, 0.05 + 21 * kDt, 3 * kDt);
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_GE(s.overruns, 21u);
  EXPECT_GE(s.longest_overrun_burst, 21u);
  EXPECT_EQ(s.paced_cycles, s.cycles);
}

}  // namespace
}  // namespace shakelab::rt

// The planned stop of real jobs on the nonlinear simulator (two-storey building, Table 1
// noise), built by jobs::build_run_job and run by rt::run_blocking as the service runs them:
// an FL run without TVC drifting into the stroke interlock (the scenario), operator
// aborts of an FL+TVC run and of a classical run at full level. Each stop is judged from the
// recording: the acceleration it added to the faded reference, measured and true, against
// interlocks.stop_accel_limit_m_s2; the valve never held at its limit; the table never into
// the simulator's end-stop cushion (5 mm before v0/Aw); back at rest at centre.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>

#include "analytic_identification.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/run_metrics.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/reference.hpp"

namespace shakelab::jobs {
namespace {

// The simulated plant, raising an abort flag at `abort_at_s` of plant time, recording the
// true displacement, and passing the simulator's truth on (io::SimulationTruth).
class Watched final : public io::Plant, public io::SimulationTruth {
 public:
  Watched(io::SimulatedPlant& p, double abort_at_s) : p_(p), abort_at_s_(abort_at_s) {}
  void reset() override { p_.reset(); }
  io::Measurements read() const noexcept override { return p_.read(); }
  void write(double v) noexcept override { p_.write(v); }
  void advance() noexcept override {
    p_.advance();
    max_abs_x = std::max(max_abs_x, std::abs(p_.true_state().table_x_m()));
    if (p_.read().t_s >= abort_at_s_) abort.store(true);
  }
  double dt_s() const noexcept override { return p_.dt_s(); }
  io::PlantKind kind() const noexcept override { return p_.kind(); }
  double true_table_accel_m_s2() const noexcept override { return p_.true_table_accel_m_s2(); }
  bool sensor_noise_enabled() const noexcept override { return p_.sensor_noise_enabled(); }

  std::atomic<bool> abort{false};
  double max_abs_x = 0.0;

 private:
  io::SimulatedPlant& p_;
  double abort_at_s_;
};

struct Outcome {
  std::unique_ptr<rt::Job> job;
  double max_abs_x = 0.0;
  double final_true_x = 0.0, final_true_v = 0.0;
};

Outcome run(control::ControllerKind kind, bool noise, double abort_at_s, double fade_s,
            bool f2_reference_velocity = true) {
  const plant::PlantParams pp;
  const KnownPlant known = KnownPlant::from(pp);
  const sysid::IdentificationResult ident = testing::analytic_identification(pp);
  signal::RandomReferenceSpec rs;  // the paper's: 1-80 Hz, 20 s, Hann, 25 m/s^2 peak
  rs.dt_s = pp.dt_s;
  RunInputs in;
  in.a_ref_m_s2 = signal::random_reference(rs);
  in.controller.kind = kind;
  in.controller.variant = control::Variant::kImproved;
  in.controller.if_shaping.f2_reference_velocity = f2_reference_velocity;
  in.fade_in_s = in.fade_out_s = fade_s;
  in.limits.frozen_cycles = 2000;
  Outcome out;
  out.job = build_run_job(in, known, &ident, 1);
  io::SimulatedPlant plant(pp, {noise, 11});
  Watched watched(plant, abort_at_s);
  rt::LoopConfig cfg;
  rt::run_blocking(watched, *out.job, cfg, &watched.abort);
  out.max_abs_x = watched.max_abs_x;
  out.final_true_x = plant.true_state().table_x_m();
  out.final_true_v = plant.true_state().table_v_m_s();
  return out;
}

void expect_gentle_stop(const Outcome& o, const char* name, double max_saturated_s = 0.0) {
  const rt::Job& j = *o.job;
  ASSERT_EQ(j.status, rt::JobStatus::kAborted);
  const auto s = stop_metrics(j, 1e-4);
  ASSERT_TRUE(s.has_value());
  ASSERT_TRUE(s->peak_stop_accel_true_m_s2.has_value());
  std::printf(
      "%-26s %-8s at %.3f s (x %+.4f m) mode %s, plan %.2f m/s^2 (%s) | stop accel %.2f "
      "measured, %.2f true | peak |a| %.2f measured, %.2f true | valve saturated %.4f s | "
      "%.3f s | final x %+.5f m | max |x| %.4f m\n",
      name, rt::to_string(j.abort.trip.reason), j.abort.t_s, j.recording.x[j.abort.at_sample],
      rt::to_string(j.abort.mode), s->planned_decel_m_s2, rt::to_string(s->fit),
      s->peak_stop_accel_m_s2, *s->peak_stop_accel_true_m_s2, s->peak_accel_m_s2,
      s->peak_accel_true_m_s2.value_or(NAN), s->valve_saturated_s, s->duration_s,
      s->final_displacement_m, o.max_abs_x);
  const double limit = j.limits.stop_accel_limit_m_s2;
  for (std::size_t i = j.abort.at_sample; i < j.recording.samples; ++i) {
    if (std::abs(j.recording.u[i]) >= j.limits.valve_limit_v) {
      std::printf("  at the valve limit from %.4f s (%zu cycles after the trip)\n",
                  static_cast<double>(i) * 1e-4, i - j.abort.at_sample);
      break;
    }
  }
  EXPECT_FALSE(s->above_limit);
  EXPECT_LE(s->peak_stop_accel_m_s2, limit) << "measured";
  EXPECT_LE(*s->peak_stop_accel_true_m_s2, limit) << "true";
  EXPECT_LE(s->valve_saturated_s, max_saturated_s + 1e-12);
  EXPECT_LT(o.max_abs_x, j.end_stop_m - 0.005) << "never into the cushion";
  EXPECT_TRUE(j.abort.settled);
  EXPECT_LT(std::abs(o.final_true_x), 3e-3);
  EXPECT_LT(std::abs(o.final_true_v), 0.01);
}

TEST(PlannedStopInSimulator, FlWithoutTvcDriftsIntoTheStrokeInterlock) {
  // The scenario: the service's fades (0.25 s), noise-free, and the paper's Eq 19 (F2
  // from the velocity estimate), which leaves the table a free mass that drifts.
  const Outcome o = run(control::ControllerKind::kFl, false, 1e9, 0.25, false);
  EXPECT_EQ(o.job->abort.trip.reason, rt::TripReason::kStroke);
  EXPECT_EQ(o.job->abort.mode, rt::StopMode::kWithReference);
  EXPECT_EQ(o.job->abort.actuation, rt::StopActuation::kForceRate);
  expect_gentle_stop(o, "FL, no TVC: stroke");
  EXPECT_LT(o.max_abs_x, 0.1405) << "inside the stroke limit, or nearly";
}

TEST(PlannedStopInSimulator, FlWithoutTvcWithNoise) {
  const Outcome o = run(control::ControllerKind::kFl, true, 1e9, 0.25, false);
  EXPECT_EQ(o.job->abort.trip.reason, rt::TripReason::kStroke);
  expect_gentle_stop(o, "FL, no TVC, noisy: stroke");
}

TEST(PlannedStopInSimulator, FlWithoutTvcHeldByTheOilColumnWithF2FromTheReference) {
  // The improved default since issue 19: F2 from the reference velocity leaves the oil
  // column's stiffness acting on v - v_ref, so FL alone no longer drifts into the interlock.
  const Outcome o = run(control::ControllerKind::kFl, false, 1e9, 0.25);
  EXPECT_EQ(o.job->status, rt::JobStatus::kCompleted);
  std::printf("FL, no TVC, F2 from v_ref: %s, max |x| %.4f m\n", rt::to_string(o.job->status),
              o.max_abs_x);
  EXPECT_LT(o.max_abs_x, 0.1);
}

// With Eq 19's F2 from the reference velocity (the improved default since issue 19) the valve
// touches its limit for one cycle 0.3 ms after the trip (measured; none with the paper's F2
// from the estimate, same stop acceleration 0.58 m/s^2 true): the stop's reference velocity
// enters F2 through the oil column's 1.2e8 N/m. Bounded here at 0.5 ms, as the realtime test
// bounds it.
TEST(PlannedStopInSimulator, OperatorAbortOfAnFlTvcRunAtFullLevel) {
  // 6 s into the 20 s reference, where the Hann window is at 80 % of its 25 m/s^2 peak.
  const Outcome o = run(control::ControllerKind::kFlTvc, true, 6.0, 0.25);
  EXPECT_EQ(o.job->abort.trip.reason, rt::TripReason::kOperator);
  EXPECT_NEAR(o.job->abort.t_s, 6.0, 2e-4);
  expect_gentle_stop(o, "FL+TVC, noisy: operator", 0.0005);
}

TEST(PlannedStopInSimulator, OperatorAbortOfAClassicalRunAtFullLevel) {
  const Outcome o = run(control::ControllerKind::kClassical, false, 6.0, 0.25);
  EXPECT_EQ(o.job->abort.trip.reason, rt::TripReason::kOperator);
  EXPECT_EQ(o.job->abort.actuation, rt::StopActuation::kValve);
  expect_gentle_stop(o, "classical: operator");
}

}  // namespace
}  // namespace shakelab::jobs

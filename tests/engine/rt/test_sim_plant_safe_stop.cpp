// The abort path on the production SimulatedPlant (nonlinear actuator, two-storey building,
// Table 1 noise): a stroke trip on an open-loop drift and an operator abort of a noisy run
// both end with the table at rest near centre, the end stops never reached.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/simulated_plant.hpp"
#include "engine/rt/loop.hpp"
#include "rt_test_support.hpp"

namespace shakelab::rt {
namespace {

using testing::kPi;

struct Tracker : io::Plant {
  explicit Tracker(io::SimulatedPlant& p) : p_(p) {}
  void reset() override { p_.reset(); }
  io::Measurements read() const noexcept override { return p_.read(); }
  void write(double v) noexcept override { p_.write(v); }
  void advance() noexcept override {
    p_.advance();
    max_abs_x = std::max(max_abs_x, std::abs(p_.true_state().table_x_m()));
  }
  double dt_s() const noexcept override { return p_.dt_s(); }
  io::PlantKind kind() const noexcept override { return p_.kind(); }
  io::SimulatedPlant& p_;
  double max_abs_x = 0.0;
};

void expect_at_rest_near_centre(const io::SimulatedPlant& plant, const Tracker& t, const Job& job) {
  const plant::PlantState& s = plant.true_state();
  const double end_stop = plant.params().hydraulic.end_stop_m();
  EXPECT_TRUE(job.abort.settled);
  EXPECT_LT(t.max_abs_x, end_stop);
  EXPECT_LT(std::abs(s.table_x_m()), 4e-3);
  EXPECT_LT(std::abs(s.table_v_m_s()), 0.01);
}

TEST(SimPlantSafeStop, StrokeTripOnAnOpenLoopDriftWithNoise) {
  const plant::PlantParams params;
  io::SimulatedPlant plant(params, {true, 5});
  Tracker tracked(plant);
  const double dt = params.dt_s;
  auto job = testing::make_job(
      1, 40000,
      [](double) {
        control::Setpoint s;
        s.u_ff_v = 0.8;
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->fade_in_s = 0.1;
  job->limits.frozen_cycles = 2000;  // noisy sensors never repeat
  job->prepare(dt, params.hydraulic.end_stop_m());
  LoopConfig cfg;
  run_blocking(tracked, *job, cfg);
  EXPECT_EQ(job->status, JobStatus::kAborted);
  EXPECT_EQ(job->abort.trip.reason, TripReason::kStroke) << to_string(job->abort.trip.reason);
  expect_at_rest_near_centre(plant, tracked, *job);
}

TEST(SimPlantSafeStop, OperatorAbortOfANoisyRun) {
  const plant::PlantParams params;
  io::SimulatedPlant plant(params, {true, 9});
  Tracker tracked(plant);
  const double dt = params.dt_s;
  auto job = testing::make_job(
      2, 30000,
      [](double t) {
        control::Setpoint s;
        s.u_ff_v = 0.3 * std::cos(2 * kPi * 2.0 * t);
        return s;
      },
      std::make_unique<testing::FeedForwardOnly>());
  job->fade_in_s = 0.2;
  job->limits.frozen_cycles = 2000;
  job->prepare(dt, params.hydraulic.end_stop_m());
  std::atomic<bool> abort{false};
  // A plant decorator raises the abort flag at 1 s of plant time; run_blocking polls it.
  struct AbortAt : Tracker {
    AbortAt(io::SimulatedPlant& p, std::atomic<bool>& f) : Tracker(p), flag(f) {}
    void advance() noexcept override {
      Tracker::advance();
      if (p_.read().t_s >= 1.0) flag.store(true);
    }
    std::atomic<bool>& flag;
  } aborting(plant, abort);
  LoopConfig cfg;
  run_blocking(aborting, *job, cfg, &abort);
  EXPECT_EQ(job->status, JobStatus::kAborted);
  EXPECT_EQ(job->abort.trip.reason, TripReason::kOperator);
  EXPECT_NEAR(job->abort.t_s, 1.0, 2 * dt);
  expect_at_rest_near_centre(plant, aborting, *job);
}

}  // namespace
}  // namespace shakelab::rt

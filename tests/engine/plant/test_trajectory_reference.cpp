// The plant's hot path against a readable reference (issue 13 item 5, issue 17): over long
// noisy runs the engine's SimulatedPlant and plant::step() give the same trajectory, bit for
// bit, as the frozen reference of baseline_plant.hpp, and within that reference the textbook
// RK4 on the readable derivative and the compact FSAL path agree bit for bit as well. The runs
// go through the valve null thousands of times, into the end-stop buffer (substeps, clamps) and
// back, with feedback from the noisy sensors so that the noise reaches the state.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "baseline_plant.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace shakelab::plant {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// First state entry whose bits differ, or -1. Entries: x[0..8], v[0..8], p1, p2, spool.
int first_difference(const PlantState& a, const PlantState& b) {
  for (int i = 0; i < kMaxDof; ++i) {
    if (!same_bits(a.x_m[i], b.x_m[i])) return i;
    if (!same_bits(a.v_m_s[i], b.v_m_s[i])) return kMaxDof + i;
  }
  if (!same_bits(a.p1_pa, b.p1_pa)) return 2 * kMaxDof;
  if (!same_bits(a.p2_pa, b.p2_pa)) return 2 * kMaxDof + 1;
  if (!same_bits(a.spool_m, b.spool_m)) return 2 * kMaxDof + 2;
  return -1;
}

// A command that exercises the plant: a 1-100 Hz multisine, a PD on the *measured*
// displacement and acceleration (so the sensor noise feeds back into the trajectory), and,
// between 8 and 8.4 s, a hard push into the end stop at full valve opening.
double command_v(long k, const io::Measurements& m) {
  const double t = static_cast<double>(k) * 1e-4;
  constexpr double kF[] = {1.3, 4.7, 9.1, 17.0, 31.0, 47.0, 63.0, 88.0, 99.0};
  double u = 0.0;
  for (int i = 0; i < 9; ++i)
    u += 0.05 * std::sin(2.0 * std::numbers::pi * kF[i] * t + 0.7 * i * i);
  u += -20.0 * m.x_m - 0.02 * m.a_m_s2;
  if (t >= 8.0 && t < 8.4) u = 10.0;
  return u;
}

struct Counts {
  long steps = 0;
  long multi_substep = 0;  // steps where the stiffness guard split the step
  long null_crossings = 0;
  double max_x = 0.0;
};

// Runs the engine's SimulatedPlant and the reference side by side; returns at the first
// difference (state or measurement) with a failure, else the coverage figures.
Counts compare_plants(const PlantParams& p, bool noise, std::uint64_t seed, long cycles) {
  io::SimulatedPlant fast(p, {noise, seed});
  baseline::SimulatedPlant ref(p, noise, seed);
  Counts c;
  double y_prev = 0.0;
  for (long k = 0; k < cycles; ++k) {
    const io::Measurements mf = fast.read(), mr = ref.read();
    const double mfv[] = {mf.t_s,   mf.x_m,   mf.a_m_s2, mf.spool_m,     mf.p1_pa,
                          mf.p2_pa, mf.ps_pa, mf.pr_pa,  mf.load_cell_n, mf.valve_cmd_v};
    const double mrv[] = {mr.t_s,   mr.x_m,   mr.a_m_s2, mr.spool_m,     mr.p1_pa,
                          mr.p2_pa, mr.ps_pa, mr.pr_pa,  mr.load_cell_n, mr.valve_cmd_v};
    for (int i = 0; i < 10; ++i) {
      if (!same_bits(mfv[i], mrv[i])) {
        ADD_FAILURE() << "measurement " << i << " differs at cycle " << k << ": " << mfv[i]
                      << " vs " << mrv[i];
        return c;
      }
    }
    const double u = command_v(k, mr);
    if (substeps_needed(ref.model(), ref.true_state(), std::clamp(u, -10.0, 10.0)) > 1) {
      ++c.multi_substep;
    }
    fast.write(u);
    ref.write(u);
    fast.advance();
    ref.advance();
    const int d = first_difference(fast.true_state(), ref.true_state());
    if (d >= 0) {
      ADD_FAILURE() << "state entry " << d << " differs after cycle " << k;
      return c;
    }
    if (!same_bits(fast.true_table_accel_m_s2(), ref.true_table_accel_m_s2())) {
      ADD_FAILURE() << "true acceleration differs after cycle " << k;
      return c;
    }
    const double y = ref.true_state().spool_m;
    if ((y >= 0.0) != (y_prev >= 0.0)) ++c.null_crossings;
    y_prev = y;
    c.max_x = std::max(c.max_x, std::abs(ref.true_state().x_m[0]));
    ++c.steps;
  }
  return c;
}

TEST(PlantTrajectoryReference, EngineMatchesReferenceOverLongNoisyRun) {
  // 20 s (200,000 cycles), the paper's plant, noise on every sensor and on the valve input.
  const PlantParams p;
  const Counts c = compare_plants(p, true, 42, 200000);
  EXPECT_EQ(c.steps, 200000);
  // The run covered what can differ: the null of the valve and the stiff end-stop region.
  EXPECT_GT(c.null_crossings, 500);
  EXPECT_GT(c.multi_substep, 100);
  EXPECT_GT(c.max_x, make_plant_model(p).contact_start_m);
}

TEST(PlantTrajectoryReference, EngineMatchesReferenceWithLeakageFrictionAndLoadCell) {
  PlantParams p;
  p.hydraulic.leak_cross_m3_s_pa = 2e-13;
  p.hydraulic.leak_bearing1_m3_s_pa = 1e-13;
  p.hydraulic.leak_bearing2_m3_s_pa = 1.5e-13;
  p.hydraulic.bearing1_pressure_pa = 1e5;
  p.hydraulic.bearing2_pressure_pa = 2e5;
  p.structure.rail_friction_n = 300.0;
  p.sensors.force_gain_n_v = 5000.0;
  const Counts c = compare_plants(p, true, 7, 100000);
  EXPECT_EQ(c.steps, 100000);
}

TEST(PlantTrajectoryReference, EngineMatchesReferenceForEveryBuildingSize) {
  for (int storeys : {0, 1, 3, 8}) {
    SCOPED_TRACE(storeys);
    PlantParams p;
    p.structure.storeys = storeys;
    const Counts c = compare_plants(p, true, 3 + storeys, 30000);
    EXPECT_EQ(c.steps, 30000);
  }
}

TEST(PlantTrajectoryReference, EngineMatchesReferenceNoiseFree) {
  const Counts c = compare_plants(PlantParams{}, false, 1, 100000);
  EXPECT_EQ(c.steps, 100000);
}

// Within the reference: the textbook RK4 on the readable derivative (one derivative per stage,
// PlantState throughout) and the compact FSAL path of the hot code, bit for bit; and the
// engine's plain step() (no FSAL cache) against the textbook one.
TEST(PlantTrajectoryReference, ReadableRk4MatchesHotPaths) {
  const PlantParams p;
  const PlantModel m = make_plant_model(p);
  PlantState readable = rest_state(m), hot = readable, engine = readable;
  PlantStateDerivative d = baseline::derivative(m, hot, 0.0);
  baseline::GaussianRng rng(5);
  long multi = 0;
  for (long k = 0; k < 100000; ++k) {
    io::Measurements meas;
    meas.x_m = readable.x_m[0] + 1e-4 * rng.normal();
    meas.a_m_s2 = baseline::derivative(m, readable, 0.0).v_m_s[0] + 0.03 * rng.normal();
    const double u = command_v(k, meas) + 0.01 * rng.normal();
    if (baseline::substeps_needed(m, readable, std::clamp(u, -10.0, 10.0)) > 1) ++multi;
    baseline::readable_step(m, readable, u);
    baseline::step(m, hot, u, d);
    step(m, engine, u);
    ASSERT_EQ(first_difference(readable, hot), -1) << "reference hot path, cycle " << k;
    ASSERT_EQ(first_difference(readable, engine), -1) << "engine step(), cycle " << k;
    const double u_sat = std::clamp(u, -m.valve_limit_v, m.valve_limit_v);  // as step() applies it
    const PlantStateDerivative dr = baseline::derivative(m, readable, u_sat);
    const PlantStateDerivative de = derivative(m, engine, u_sat);
    ASSERT_EQ(first_difference(dr, d), -1) << "FSAL derivative, cycle " << k;
    ASSERT_EQ(first_difference(dr, de), -1) << "engine derivative(), cycle " << k;
  }
  EXPECT_GT(multi, 100);
}

}  // namespace
}  // namespace shakelab::plant

// Step halving justifies RK4 at dt = 1e-4 s. The input is piecewise constant on the 1e-4 s
// grid in every run (the refined runs hold it over 2 or 4 substeps), so all runs approximate
// the same exact solution and their differences measure the integrator alone.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/plant/dynamics.hpp"
#include "engine/plant/plant_model.hpp"

namespace shakelab::plant {
namespace {

// 1-100 Hz multisine plus a bias, in volts.
double input_v(int coarse_index, double amp_each_v, double bias_v) {
  const double t = coarse_index * 1e-4;
  double u = bias_v;
  const double f[] = {1.3, 4.7, 9.1, 17.0, 31.0, 47.0, 63.0, 88.0, 99.0};
  for (int i = 0; i < 9; ++i) {
    u += amp_each_v * std::sin(2.0 * std::numbers::pi * f[i] * t + 0.7 * i * i);
  }
  return u;
}

PlantState run(int refine, double amp_each_v, double bias_v) {
  PlantParams p;
  p.dt_s = 1e-4 / refine;
  const PlantModel m = make_plant_model(p);
  PlantState s = rest_state(m);
  for (int k = 0; k < 10000; ++k) {  // 1 s
    const double u = input_v(k, amp_each_v, bias_v);
    for (int r = 0; r < refine; ++r) step(m, s, u);
  }
  return s;
}

struct Diff {
  double x = 0, v = 0, p = 0, y = 0;
};
Diff diff(const PlantState& a, const PlantState& b) {
  Diff d;
  for (int i = 0; i < 3; ++i) {
    d.x = std::max(d.x, std::abs(a.x_m[i] - b.x_m[i]));
    d.v = std::max(d.v, std::abs(a.v_m_s[i] - b.v_m_s[i]));
  }
  d.p = std::max(std::abs(a.p1_pa - b.p1_pa), std::abs(a.p2_pa - b.p2_pa));
  d.y = std::abs(a.spool_m - b.spool_m);
  return d;
}

TEST(PlantStepHalving, BroadbandThroughValveNullAgreesWithHalfStep) {
  // Zero-mean multisine, ~0.5 V peak: the spool crosses its null many times, the table moves
  // ~ +-2 mm and the pressures swing a few MPa.
  const PlantState s1 = run(1, 0.06, 0.0), s2 = run(2, 0.06, 0.0);
  ASSERT_GT(std::abs(s1.x_m[0]) + std::abs(s1.v_m_s[0]), 1e-4);  // the plant did move
  const Diff d = diff(s1, s2);
  // Tolerances after 1 s (measured ~1.1 Pa, 2e-10 m, 1e-8 m/s): 5 Pa on pressures out of
  // 14 MPa, 1e-9 m on displacements, 1e-7 m/s on velocities, 1e-12 m on the spool.
  EXPECT_LT(d.p, 5.0);
  EXPECT_LT(d.x, 1e-9);
  EXPECT_LT(d.v, 1e-7);
  EXPECT_LT(d.y, 1e-12);
}

TEST(PlantStepHalving, FourthOrderConvergenceAwayFromValveNull) {
  // With a 0.3 V bias the spool stays on one branch of Eqs 2-3 and the right-hand side is
  // smooth: RK4's error must shrink ~16x per halving. (Across the null the flow's slope in y
  // jumps, by g (f(Ps-P1) - f(P1-PR)), and the observed order drops towards 2; the
  // absolute error there is the previous test's.)
  const PlantState s1 = run(1, 0.03, 0.3), s2 = run(2, 0.03, 0.3), s4 = run(4, 0.03, 0.3);
  ASSERT_GT(s1.x_m[0], 0.03);  // ~0.07 m/s drift for 1 s: well inside the stroke
  ASSERT_LT(s1.x_m[0], 0.14);
  const Diff d12 = diff(s1, s2), d24 = diff(s2, s4);
  // Measured ratio 16.0 (pressure) and 16.1 (displacement); accept 12-20.
  EXPECT_GT(d12.p / d24.p, 12.0) << d12.p << " vs " << d24.p;
  EXPECT_LT(d12.p / d24.p, 20.0) << d12.p << " vs " << d24.p;
  EXPECT_GT(d12.x / d24.x, 12.0) << d12.x << " vs " << d24.x;
  EXPECT_LT(d12.p, 0.05);  // Pa, measured 3e-3
}

}  // namespace
}  // namespace shakelab::plant

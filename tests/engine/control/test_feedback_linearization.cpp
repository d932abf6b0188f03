// Eq 19 inverts Eq 11: the spool it asks for, put into the flow laws (Eqs 2-3) and the chamber
// equations (Eqs 4-5) written out independently here, gives back the desired pressure-force
// derivative. Also the |F1| guard, the clamp of Eq 20 and the held-command inversion.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "engine/control/feedback_linearization.hpp"

namespace shakelab::control {
namespace {

FlParams table1() {
  sysid::HydraulicEstimate e;
  e.area_m2 = 5.9e-3;
  e.bulk_modulus_pa = 1.5e9;
  e.flow_gain = 0.611 * 6.6797e-2 * std::sqrt(2.0 / 850.0);
  e.spool_gain_m_v = 1.8e-4;
  e.spool_time_constant_s = 1e-2;
  return FlParams::from_estimate(e, 8.86e-4, 28e6, 0.0, 10.0);
}

double sgnsqrt(double d) { return d >= 0 ? std::sqrt(d) : -std::sqrt(-d); }

// Aw (dP1/dt - dP2/dt) from Eqs 2-5 directly (no leakage).
double force_derivative(const FlParams& p, double y, double x, double v, double p1, double p2) {
  const double g = p.flow_gain;
  const double ps = p.supply_pressure_pa, pr = p.return_pressure_pa;
  const double q1 = y >= 0 ? g * y * sgnsqrt(ps - p1) : g * y * sgnsqrt(p1 - pr);
  const double q2 = y >= 0 ? g * y * sgnsqrt(p2 - pr) : g * y * sgnsqrt(ps - p2);
  const double v1 = p.chamber_volume_m3 + p.area_m2 * x;
  const double v2 = p.chamber_volume_m3 - p.area_m2 * x;
  const double dp1 = p.bulk_modulus_pa / v1 * (q1 - p.area_m2 * v);
  const double dp2 = p.bulk_modulus_pa / v2 * (-q2 + p.area_m2 * v);
  return p.area_m2 * (dp1 - dp2);
}

TEST(FeedbackLinearization, NominalF1AtMidStroke) {
  const FlParams p = table1();
  const FlTerms t = fl_terms(p, true, 0.0, 0.0, 14e6, 14e6);
  // beta Aw g (2 sqrt(Ps/2) / v0), computed by hand: 1.5e9*5.9e-3*1.9797e-3*2*3741.66/8.86e-4
  EXPECT_NEAR(t.f1, 1.4797e11, 1e-3 * 1.4797e11);
  EXPECT_NEAR(fl_terms(p, false, 0.0, 0.0, 14e6, 14e6).f1, t.f1, 1e-6 * t.f1);
  EXPECT_DOUBLE_EQ(t.f2, 0.0);
}

TEST(FeedbackLinearization, SpoolDemandImposesDesiredForceDerivative) {
  const FlParams p = table1();
  struct Case {
    double x, v, p1, p2, dp;
  };
  const Case cases[] = {
      {0.0, 0.0, 14e6, 14e6, 2e6}, {0.03, 0.4, 20e6, 8e6, -5e6},  {-0.05, -0.3, 6e6, 22e6, 3e7},
      {0.1, 0.2, 26e6, 2e6, 1e5},  {-0.12, 0.5, 1e6, 27e6, -8e6},
  };
  for (const auto& c : cases) {
    for (bool positive : {true, false}) {
      const FlTerms t = fl_terms(p, positive, c.x, c.v, c.p1, c.p2);
      const double y = fl_spool_demand(p, t, c.dp);
      // The branch chosen must be the one the spool's sign implies for Eq 19 to be exact.
      if ((y >= 0) != positive) continue;
      const double imposed = force_derivative(p, y, c.x, c.v, c.p1, c.p2);
      EXPECT_NEAR(imposed, c.dp, 1e-9 * (std::abs(c.dp) + 1e6)) << "x=" << c.x << " dp=" << c.dp;
    }
  }
}

TEST(FeedbackLinearization, F1GuardKeepsDemandFinite) {
  const FlParams p = table1();
  // Chamber 1 at supply and chamber 2 at return: F1+ = 0 exactly.
  const FlTerms t = fl_terms(p, true, 0.0, 0.0, 28e6, 0.0);
  EXPECT_NEAR(t.f1, 0.0, 1e-6);
  const double y = fl_spool_demand(p, t, 1e6);
  EXPECT_TRUE(std::isfinite(y));
  EXPECT_NEAR(y, 1e6 / (kF1GuardFraction * p.nominal_f1()), 1e-9 * std::abs(y));
}

TEST(SpoolInversion, Eq20AndClamp) {
  const FlParams p = table1();
  EXPECT_NEAR(spool_inversion_voltage(p, 1.8e-5, 0.0), 0.1, 1e-12);
  EXPECT_NEAR(spool_inversion_voltage(p, 0.0, 1.8e-3), 0.1, 1e-12);  // tau * dy / C_sp
  EXPECT_DOUBLE_EQ(spool_inversion_voltage(p, 1.0, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(spool_inversion_voltage(p, -1.0, 0.0), -10.0);
}

TEST(SpoolInversion, HeldCommandReachesTargetInOneStep) {
  const FlParams p = table1();
  const double dt = 1e-4;
  const double y0 = 3e-5, target = 3.2e-5;
  const double u = held_command_inversion_voltage(p, dt, y0, target);
  // Exact solution of Eq 1 with u held over dt.
  const double e = std::exp(-dt / p.spool_time_constant_s);
  EXPECT_NEAR(e * y0 + (1 - e) * p.spool_gain_m_v * u, target, 1e-15);
}

TEST(FeedbackLinearization, RejectsNonPhysicalEstimates) {
  sysid::HydraulicEstimate e;  // all zero
  EXPECT_THROW(FlParams::from_estimate(e, 8.86e-4, 28e6, 0.0, 10.0), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::control

// The controller's per-cycle forms with their constants precomputed (issue 17) give the same
// numbers, bit for bit, as the readable free functions, across the guard and the clamp.
namespace shakelab::control {
namespace {
TEST(FeedbackLinearization, PrecomputedFormsMatchFreeFunctionsBitForBit) {
  const FlParams p = table1();
  const double guard = f1_guard(p);
  EXPECT_EQ(guard, kF1GuardFraction * p.nominal_f1());
  const HeldCommandInversion held(p, 1e-4);
  int guarded = 0, clamped = 0;
  for (int i = -200; i <= 200; ++i) {
    FlTerms t;
    t.f1 = 1e-4 * guard * i * i * i;  // from far below the guard to far above it
    t.f2 = 3e5 * std::sin(0.37 * i);
    t.f3 = 1e3 * std::cos(0.11 * i);
    const double dp = 4e6 * std::sin(0.05 * i);
    guarded += std::abs(t.f1) < guard;
    EXPECT_EQ(fl_spool_demand(t, dp, guard), fl_spool_demand(p, t, dp)) << i;
    const double y_now = 1.8e-3 * std::sin(0.21 * i), y_target = 1.8e-3 * std::cos(0.013 * i);
    const double u = held.voltage(y_now, y_target);
    clamped += std::abs(u) == p.valve_limit_v;
    EXPECT_EQ(u, held_command_inversion_voltage(p, 1e-4, y_now, y_target)) << i;
  }
  EXPECT_GT(guarded, 10);
  EXPECT_GT(clamped, 10);
}
}  // namespace
}  // namespace shakelab::control

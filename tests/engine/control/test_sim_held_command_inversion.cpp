// The improved variant's spool inversion (issue 8), in the simulator with the TRUE parameters:
// with the command held over each step, held_command_inversion_voltage puts the spool exactly
// on the target at the end of the step (Eq 1 solved exactly), whereas Eq 20 with BDF4 lags it
// by about half a step. The plant integrates Eq 1 with RK4, whose error on this linear,
// slow (tau = 100 dt) equation is ~(dt/tau)^5/120 ~ 1e-12 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/control/complementary_filter.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/io/simulated_plant.hpp"
#include "true_fl_params.hpp"

namespace shakelab::control {
namespace {

constexpr double kPi = std::numbers::pi;

using testing::true_fl;

// RMS of (spool at t_n+1 - y_des of cycle n) relative to the rms of y_des, for a sinusoidal
// desired force derivative at f_hz, TVC off.
double spool_tracking_rel(Variant v, double f_hz) {
  plant::PlantParams pp;
  io::SimulatedPlant plant(pp);
  FlTvcOptions o;
  o.tvc_enabled = false;
  o.variant = v;
  FlTvcController c(true_fl(pp), o);
  ComplementaryVelocityFilter velocity(pp.dt_s, 2.0);
  double e2 = 0, r2 = 0;
  for (int n = 0; n < 2000; ++n) {
    const double t = n * pp.dt_s;
    const double fade = t < 0.05 ? 0.5 * (1 - std::cos(kPi * t / 0.05)) : 1.0;
    Setpoint sp;
    sp.dp_des_n_s = 2e4 * 2 * kPi * f_hz * fade * std::cos(2 * kPi * f_hz * t);
    const io::Measurements m = plant.read();
    plant.write(c.update(m, velocity.update(m.x_m, m.a_m_s2), sp));
    plant.advance();
    if (t > 0.1) {
      const double d = plant.true_state().spool_m - c.last().y_des_m;
      e2 += d * d;
      r2 += c.last().y_des_m * c.last().y_des_m;
    }
  }
  return std::sqrt(e2 / r2);
}

TEST(HeldCommandInversionInSimulator, SpoolReachesTheTargetAtTheEndOfEachStep) {
  for (double f : {10.0, 40.0, 80.0}) {
    const double improved = spool_tracking_rel(Variant::kImproved, f);
    const double paper = spool_tracking_rel(Variant::kPaper, f);
    // Near numerical precision: RK4 of Eq 1 and rounding (measured 1.5e-11 .. 8e-11).
    EXPECT_LT(improved, 1e-8) << f << " Hz";
    // Eq 20 with BDF4 misses the end-of-step target by a fraction of a step of y_des' motion
    // (2 pi f dt relative per step): the comparison shows the check is not vacuous.
    EXPECT_GT(paper, 1e4 * improved) << f << " Hz";
    EXPECT_GT(paper, 0.1 * 2 * kPi * f * 1e-4) << f << " Hz";
    std::printf("%g Hz: spool vs end-of-step target, improved %.3g, paper (Eq 20) %.3g\n", f,
                improved, paper);
  }
}

}  // namespace
}  // namespace shakelab::control

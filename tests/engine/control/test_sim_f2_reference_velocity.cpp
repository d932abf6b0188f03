// Eq 19's F2 term with the reference velocity (IfShaping::f2_reference_velocity, issue 19), in
// the simulator with the TRUE hydraulics and no TVC. A force step F0 is asked for while the
// reference stays at rest. With F2 cancelling the reference velocity (0), the FL law leaves the
// oil column's reaction -k_h v in place: d(Aw dP)/dt = dp_des - k_h v, so Aw dP = F0 - k_h x and
// the table settles where the force vanishes, x = F0 / k_h with k_h = 2 beta Aw^2 / v0 (model.md:
// 1.179e8 N/m). With F2 cancelling the estimated velocity (the paper's Eq 19) the table is a
// free mass under F0 and runs away (x ~ F0 t^2 / 2m). Also the law itself, exactly, and the
// one switch that selects it (controller.if_shaping.f2_reference_velocity, improved only).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/control/complementary_filter.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/io/simulated_plant.hpp"
#include "true_fl_params.hpp"

namespace shakelab::control {
namespace {

struct Outcome {
  double mean_x_m = 0.0;  ///< over the last 0.5 s of 1.5 s
  double final_x_m = 0.0;
};

Outcome force_step(bool f2_reference_velocity, double f0_n) {
  plant::PlantParams pp;
  io::SimulatedPlant plant(pp);
  FlTvcOptions o;
  o.tvc_enabled = false;
  o.variant = Variant::kImproved;
  o.f2_reference_velocity = f2_reference_velocity;
  FlTvcController c(testing::true_fl(pp), o);
  // The loop's velocity estimate (one per cycle, rt): measured x and a, 2 Hz crossover.
  ComplementaryVelocityFilter v_hat(pp.dt_s, 2.0);
  const int n_ramp = 100;  // F0 built up over 10 ms
  const int n_total = 15000;
  double sum = 0.0;
  int count = 0;
  for (int n = 0; n < n_total; ++n) {
    Setpoint sp;  // reference at rest: a, v, d = 0
    sp.dp_des_n_s = n < n_ramp ? f0_n / (n_ramp * pp.dt_s) : 0.0;
    const auto m = plant.read();
    plant.write(c.update(m, v_hat.update(m.x_m, m.a_m_s2), sp));
    plant.advance();
    if (n >= n_total - 5000) {
      sum += plant.true_state().table_x_m();
      ++count;
    }
  }
  return {sum / count, plant.true_state().table_x_m()};
}

TEST(F2ReferenceVelocityInSimulator, OilColumnHoldsTheTableWhereTheForceVanishes) {
  const plant::PlantParams pp;
  const auto& h = pp.hydraulic;
  const double k_h = 2.0 * h.bulk_modulus_pa * h.area_m2 * h.area_m2 / h.chamber_volume_m3;
  const double f0 = 1000.0;
  const auto with_ref = force_step(true, f0);
  const auto with_estimate = force_step(false, f0);
  std::printf(
      "force step %g N: x/(F0/k_h) = %.4f with v_ref in F2; %.4g m (free mass) with v_hat\n", f0,
      with_ref.mean_x_m / (f0 / k_h), with_estimate.final_x_m);
  // The settled displacement is F0/k_h (8.5 um); the lightly damped oil-column oscillation
  // averages out over 0.5 s, and k_h varies with x by (Aw x / v0)^2 ~ 1e-8: 2 % covers the
  // O(dt) error of evaluating Eq 19 at the start of each step (measured 0.1 %).
  EXPECT_NEAR(with_ref.mean_x_m, f0 / k_h, 0.02 * f0 / k_h);
  // The paper's F2 leaves a free mass: F0 alone moves it by F0 t^2 / 2 m = 0.2 mm in 1.5 s, and
  // any bias of the law integrates twice (measured 86 mm): far beyond the spring's 8.5 um.
  EXPECT_GT(std::abs(with_estimate.final_x_m), 10.0 * f0 / k_h);
}

// At rest (v_hat = 0) with a reference velocity v_ref, the spool demand differs by exactly
// -F2(v_ref)/F1 = beta Aw^2 v_ref (1/V1 + 1/V2) / F1; the TVC's own velocity term is unaffected
// (no TVC here).
/// The improved FL law without TVC at rest, mid-stroke, both chambers at 14 MPa, asked for
/// dp_des = 1e5 N/s while the reference moves at 0.3 m/s.
struct AtRest {
  FlParams fl = testing::true_fl(plant::PlantParams{});
  FlTvcOptions o;
  io::Measurements m;
  Setpoint sp;
  AtRest() {
    o.tvc_enabled = false;
    o.variant = Variant::kImproved;
    m.p1_pa = m.p2_pa = 14e6;
    sp.v_ref_m_s = 0.3;
    sp.dp_des_n_s = 1e5;
  }
};

TEST(F2ReferenceVelocity, ReferenceVelocityEntersF2Exactly) {
  AtRest r;
  const FlParams& fl = r.fl;
  FlTvcOptions& o = r.o;
  const io::Measurements& m = r.m;
  const Setpoint& sp = r.sp;
  FlTvcController estimate(fl, o);
  o.f2_reference_velocity = true;
  FlTvcController reference(fl, o);
  (void)estimate.update(m, 0.0, sp);
  (void)reference.update(m, 0.0, sp);
  const FlTerms t = fl_terms(fl, true, 0.0, 0.3, 14e6, 14e6);
  const FlTerms t0 = fl_terms(fl, true, 0.0, 0.0, 14e6, 14e6);
  EXPECT_NEAR(estimate.last().y_des_m, fl_spool_demand(fl, t0, 1e5), 1e-15);
  EXPECT_NEAR(reference.last().y_des_m, fl_spool_demand(fl, t, 1e5), 1e-15);
  EXPECT_GT(std::abs(reference.last().y_des_m - estimate.last().y_des_m), 1e-5);
}

// The demand computed now acts from the next step on, so F2 takes the reference velocity one
// step ahead: with a reference acceleration the demand is exactly the one of v_ref + dt a_ref.
TEST(F2ReferenceVelocity, ReferenceVelocityIsTakenOneStepAhead) {
  AtRest r;
  const FlParams& fl = r.fl;
  const FlTvcOptions& o = r.o;
  r.o.f2_reference_velocity = true;
  r.sp.a_ref_m_s2 = 200.0;  // 0.02 m/s in one step: far above the 1e-15 the demand is compared to
  FlTvcController c(fl, o);
  (void)c.update(r.m, 0.0, r.sp);
  const FlTerms ahead = fl_terms(fl, true, 0.0, 0.3 + o.dt_s * 200.0, 14e6, 14e6);
  const FlTerms now = fl_terms(fl, true, 0.0, 0.3, 14e6, 14e6);
  EXPECT_NEAR(c.last().y_des_m, fl_spool_demand(fl, ahead, 1e5), 1e-15);
  EXPECT_GT(std::abs(c.last().y_des_m - fl_spool_demand(fl, now, 1e5)), 1e-7);
}

TEST(F2ReferenceVelocity, OneSwitchForTheImprovedVariantOnly) {
  ControllerConfig cfg;
  cfg.kind = ControllerKind::kFlTvc;
  cfg.variant = Variant::kImproved;
  EXPECT_TRUE(FlTvcOptions::from_config(cfg, 1e-4).f2_reference_velocity);  // the default
  cfg.if_shaping.f2_reference_velocity = false;
  EXPECT_FALSE(FlTvcOptions::from_config(cfg, 1e-4).f2_reference_velocity);
  cfg.if_shaping.f2_reference_velocity = true;
  cfg.variant = Variant::kPaper;  // the paper's Eq 19 uses the estimate
  EXPECT_FALSE(FlTvcOptions::from_config(cfg, 1e-4).f2_reference_velocity);
}

}  // namespace
}  // namespace shakelab::control

// Eq 19's velocity term from the reference instead of the estimate: at rest (v_hat = 0) with a
// reference velocity v_ref, the spool demand differs by exactly -F2(v_ref)/F1 =
// beta Aw^2 v_ref (1/V1 + 1/V2) / F1; the TVC's own velocity term is unaffected (no TVC here).
#include <gtest/gtest.h>

#include "engine/control/fl_tvc_controller.hpp"
#include "engine/plant/plant_params.hpp"
#include "true_fl_params.hpp"

namespace shakelab::control {
namespace {

TEST(FlVelocitySource, ReferenceVelocityEntersF2) {
  const plant::PlantParams pp;
  const FlParams fl = testing::true_fl(pp);
  FlTvcOptions o;
  o.tvc_enabled = false;
  o.variant = Variant::kImproved;
  io::Measurements m;
  m.p1_pa = m.p2_pa = 14e6;
  Setpoint sp;
  sp.v_ref_m_s = 0.3;
  sp.dp_des_n_s = 1e5;
  FlTvcController estimate(fl, o);
  o.fl_velocity_from_reference = true;
  FlTvcController reference(fl, o);
  (void)estimate.update(m, 0.0, sp);
  (void)reference.update(m, 0.0, sp);
  const FlTerms t = fl_terms(fl, true, 0.0, 0.3, 14e6, 14e6);
  const FlTerms t0 = fl_terms(fl, true, 0.0, 0.0, 14e6, 14e6);
  EXPECT_NEAR(estimate.last().y_des_m, fl_spool_demand(fl, t0, 1e5), 1e-15);
  EXPECT_NEAR(reference.last().y_des_m, fl_spool_demand(fl, t, 1e5), 1e-15);
  EXPECT_GT(std::abs(reference.last().y_des_m - estimate.last().y_des_m), 1e-5);
}

}  // namespace
}  // namespace shakelab::control

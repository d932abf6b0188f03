// At rest with zero input the plant must not move: P1 = P2 = (Ps+PR)/2 with y = 0 is an exact
// equilibrium of Eqs 1-9, so the check is exact equality, not a tolerance.
#include <gtest/gtest.h>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/plant_params.hpp"

namespace shakelab::plant {
namespace {

TEST(PlantRest, ZeroInputKeepsTableAndPressuresExactly) {
  PlantParams p;
  io::SimulatedPlant plant(p);
  const double p_mid = 0.5 * (p.hydraulic.supply_pressure_pa + p.hydraulic.return_pressure_pa);
  EXPECT_DOUBLE_EQ(p_mid, 14e6);     // model.md: start at rest with P1 = P2 = Ps/2 (PR = 0)
  for (int i = 0; i < 10000; ++i) {  // 1 s
    plant.write(0.0);
    plant.advance();
  }
  const PlantState& s = plant.true_state();
  for (int i = 0; i < plant.model().dof; ++i) {
    EXPECT_EQ(s.x_m[i], 0.0) << "dof " << i;
    EXPECT_EQ(s.v_m_s[i], 0.0) << "dof " << i;
  }
  EXPECT_EQ(s.p1_pa, p_mid);
  EXPECT_EQ(s.p2_pa, p_mid);
  EXPECT_EQ(s.spool_m, 0.0);
  const io::Measurements m = plant.read();
  EXPECT_EQ(m.a_m_s2, 0.0);
  EXPECT_EQ(m.load_cell_n, 0.0);
  EXPECT_NEAR(m.t_s, 1.0, 1e-12);
}

TEST(PlantRest, RestIsEquilibriumAlsoWithFrictionAndLeakage) {
  // Symmetric leakage (bearing pressures at the mid pressure) and rail friction do not
  // disturb the rest state either.
  PlantParams p;
  p.structure.rail_friction_n = 500.0;
  p.hydraulic.leak_cross_m3_s_pa = 1e-13;
  p.hydraulic.leak_bearing1_m3_s_pa = 1e-13;
  p.hydraulic.leak_bearing2_m3_s_pa = 1e-13;
  p.hydraulic.bearing1_pressure_pa = 14e6;
  p.hydraulic.bearing2_pressure_pa = 14e6;
  io::SimulatedPlant plant(p);
  for (int i = 0; i < 5000; ++i) plant.advance();
  EXPECT_EQ(plant.true_state().x_m[0], 0.0);
  EXPECT_EQ(plant.true_state().p1_pa, 14e6);
  EXPECT_EQ(plant.true_state().p2_pa, 14e6);
}

}  // namespace
}  // namespace shakelab::plant

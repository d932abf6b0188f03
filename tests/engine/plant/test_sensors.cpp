// Sensors of SimulatedPlant beyond the noise: the load cell of Eq 22 and the reported valve
// command (saturated, the one applied over the last step).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace shakelab::io {
namespace {

TEST(PlantSensors, LoadCellIsEq22) {
  // F_p = mp a - (P1-P2) Aw + Cp xdot, from the measured a, P1, P2 and the true velocity.
  plant::PlantParams p;
  SimulatedPlant plant(p, {true, 9});
  for (int i = 0; i < 300; ++i) {
    plant.write(0.3);
    plant.advance();
  }
  const Measurements m = plant.read();
  const double expect =
      80.0 * m.a_m_s2 - (m.p1_pa - m.p2_pa) * 5.9e-3 + 1000.0 * plant.true_state().v_m_s[0];
  EXPECT_NEAR(m.load_cell_n, expect, 1e-9 * std::abs(expect) + 1e-9);
  // Noise-free, it closes the rod's own equation of motion (Eq 23 row 1),
  // mp a = (P1-P2) Aw - Cp v + F_p, and the table alone feels -F_p plus the building:
  // Mt a = -F_p + K (x_s1 - x_t) + damping, checked against the true state.
  SimulatedPlant clean(p);
  for (int i = 0; i < 300; ++i) {
    clean.write(0.3);
    clean.advance();
  }
  const Measurements c = clean.read();
  const plant::PlantState& s = clean.true_state();
  const double scale = 1e-9 * (std::abs(c.load_cell_n) + 1.0);
  EXPECT_NEAR(80.0 * c.a_m_s2, (s.p1_pa - s.p2_pa) * 5.9e-3 - 1000.0 * s.v_m_s[0] + c.load_cell_n,
              scale);
  const plant::StructureMatrices sm = plant::build_structure(p);
  double building = 0.0;
  for (int j = 0; j < 3; ++j) {
    building -= sm.stiffness(0, j) * s.x_m[j] + sm.damping(0, j) * s.v_m_s[j];
  }
  EXPECT_NEAR(3000.0 * c.a_m_s2, -c.load_cell_n + building, 1e-6 * (std::abs(building) + 1.0));
  EXPECT_GT(std::abs(c.load_cell_n), 100.0);  // a real force, not a trivial zero
}

TEST(PlantSensors, ValveCommandIsSaturated) {
  SimulatedPlant plant(plant::PlantParams{});
  plant.write(25.0);
  EXPECT_EQ(plant.read().valve_cmd_v, 0.0);  // measurements are of the last advance()
  plant.advance();
  EXPECT_EQ(plant.read().valve_cmd_v, 10.0);
  plant.write(-25.0);
  plant.advance();
  EXPECT_EQ(plant.read().valve_cmd_v, -10.0);
}

}  // namespace
}  // namespace shakelab::io

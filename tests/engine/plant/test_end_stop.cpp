// A saturated command drives the table into its end stop: the stroke never passes v0/Aw, the
// chamber volumes stay positive, the pressures stay physical, nothing becomes NaN, and the
// table leaves the stop when the command reverses.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace shakelab::io {
namespace {

struct Extremes {
  double x_max = -1e9, x_min = 1e9, p_min = 1e300, p_max = -1e300;
  bool finite = true;
};

void drive(SimulatedPlant& plant, double u, int steps, Extremes& e) {
  for (int i = 0; i < steps; ++i) {
    plant.write(u);
    plant.advance();
    const plant::PlantState& s = plant.true_state();
    for (int j = 0; j < plant.model().dof; ++j) {
      e.finite &= std::isfinite(s.x_m[j]) && std::isfinite(s.v_m_s[j]);
    }
    e.finite &= std::isfinite(s.p1_pa) && std::isfinite(s.p2_pa) && std::isfinite(s.spool_m) &&
                std::isfinite(plant.read().a_m_s2);
    e.x_max = std::max(e.x_max, s.x_m[0]);
    e.x_min = std::min(e.x_min, s.x_m[0]);
    e.p_min = std::min({e.p_min, s.p1_pa, s.p2_pa});
    e.p_max = std::max({e.p_max, s.p1_pa, s.p2_pa});
  }
}

TEST(PlantEndStop, SaturatedCommandStopsAtTheStopBothWays) {
  plant::PlantParams p;
  SimulatedPlant plant(p, {true, 1});
  const double stop = p.hydraulic.chamber_volume_m3 / p.hydraulic.area_m2;  // 0.1502 m
  Extremes e;
  drive(plant, 10.0, 3000, e);  // full opening: ~2 m/s, reaches the stop in < 0.1 s
  EXPECT_GT(e.x_max, plant.model().contact_start_m);  // it did reach the buffer
  drive(plant, 10.0, 7000, e);  // pushing on the stop with full supply pressure
  EXPECT_GT(plant.true_state().x_m[0], plant.model().contact_start_m);
  drive(plant, -10.0, 10000, e);  // back across the whole stroke into the other stop
  EXPECT_LT(e.x_min, -plant.model().contact_start_m);
  EXPECT_TRUE(e.finite);
  EXPECT_LT(e.x_max, stop);
  EXPECT_GT(e.x_min, -stop);
  // Buffer penetration small: the hard backstop (1 mm short of v0/Aw) was never needed.
  EXPECT_LT(e.x_max, plant.model().backstop_m);
  EXPECT_GT(e.x_min, -plant.model().backstop_m);
  // Pressures physical: not below the cavitation floor; above supply only by the
  // compression transient of the impact (bounded: 2 Ps here).
  EXPECT_GE(e.p_min, p.hydraulic.cavitation_pressure_pa);
  EXPECT_LT(e.p_max, 2.0 * p.hydraulic.supply_pressure_pa);
}

TEST(PlantEndStop, HardClampHoldsEvenIfTheBufferIsOverrun) {
  // Start beyond the buffer at high speed: the clamp keeps x inside v0/Aw regardless.
  plant::PlantParams p;
  const plant::PlantModel m = plant::make_plant_model(p);
  plant::PlantState s = plant::rest_state(m);
  s.x_m = {m.backstop_m - 1e-5, 0, 0};
  s.v_m_s = {50.0, 0, 0};
  plant::step(m, s, 10.0);
  EXPECT_LE(s.x_m[0], m.backstop_m);
  EXPECT_LE(s.v_m_s[0], 0.0);
  EXPECT_GT(m.v0_m3 - m.area_m2 * s.x_m[0], 0.0);
  EXPECT_TRUE(std::isfinite(s.p1_pa) && std::isfinite(s.p2_pa));
}

TEST(PlantEndStop, CavitationFloorHolds) {
  // Fling the table at 1 m/s with the valve closed: the expanding chamber would go far below
  // zero without the floor.
  plant::PlantParams p;
  const plant::PlantModel m = plant::make_plant_model(p);
  plant::PlantState s = plant::rest_state(m);
  s.v_m_s = {1.0, 1.0, 1.0};
  double p_min = 1e300;
  for (int i = 0; i < 2000; ++i) {
    plant::step(m, s, 0.0);
    p_min = std::min({p_min, s.p1_pa, s.p2_pa});
  }
  EXPECT_EQ(p_min, p.hydraulic.cavitation_pressure_pa);  // the floor was reached and held
}

}  // namespace
}  // namespace shakelab::io

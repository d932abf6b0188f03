// The composition root's loop settings: the idle hold (the stop's valve law holding the table
// at rest between jobs in realtime pacing) gets this table's valve limit, plant model and
// velocity crossover from the configuration, not the engine's literal defaults (10 V, 5080 kg).
#include <gtest/gtest.h>

#include <cmath>

#include "server/app/plant_factory.hpp"
#include "server/config/config.hpp"

namespace shakelab::server {
namespace {

TEST(PlantFactory, IdleHoldFollowsTheConfiguredPlant) {
  Config c = parse_config(R"({"server": {"pace": "realtime"},
                              "plant": {"hydraulic": {"valve_input_limit_v": 8.0},
                                        "structure": {"table_mass_kg": 3000.0}},
                              "controller": {"velocity_crossover_hz": 3.0}})",
                          "test");
  const rt::LoopConfig lc = loop_config(c);
  EXPECT_EQ(lc.pacing, rt::Pacing::kRealtime);
  EXPECT_DOUBLE_EQ(lc.idle.valve_limit_v, 8.0);
  EXPECT_DOUBLE_EQ(lc.idle.velocity_crossover_hz, 3.0);
  const auto& h = c.plant.hydraulic;
  const auto& s = c.plant.structure;
  // Everything the actuator moves: table, rod and the storeys.
  EXPECT_DOUBLE_EQ(lc.idle.model.moving_mass_kg,
                   3000.0 + h.rod_mass_kg + s.storeys * s.storey_mass_kg);
  EXPECT_DOUBLE_EQ(lc.idle.model.piston_area_m2, h.area_m2);
  EXPECT_DOUBLE_EQ(lc.idle.model.spool_time_constant_s, h.spool_time_constant_s);
  EXPECT_DOUBLE_EQ(lc.idle.model.bulk_modulus_pa, h.bulk_modulus_pa);
  // No-load velocity per volt: spool gain x flow gain x sqrt((Ps - PR) / 2) / Aw (Eq 1-2).
  EXPECT_NEAR(lc.idle.model.valve_velocity_gain_m_s_v,
              h.spool_gain_m_v * h.flow_gain() *
                  std::sqrt(0.5 * (h.supply_pressure_pa - h.return_pressure_pa)) / h.area_m2,
              1e-12);
  EXPECT_NO_THROW(lc.idle.model.validate());
}

TEST(PlantFactory, DefaultPlantHoldsWithItsOwnFigures) {
  const Config c;
  const rt::LoopConfig lc = loop_config(c);
  EXPECT_DOUBLE_EQ(lc.idle.valve_limit_v, c.plant.hydraulic.valve_input_limit_v);
  EXPECT_DOUBLE_EQ(lc.idle.velocity_crossover_hz, c.controller.velocity_crossover_hz);
  // The paper's table (Table 1): within 1 % of the engine's data-sheet defaults.
  EXPECT_NEAR(lc.idle.model.moving_mass_kg, rt::StopModel{}.moving_mass_kg, 51.0);
  EXPECT_NEAR(lc.idle.model.valve_velocity_gain_m_s_v, rt::StopModel{}.valve_velocity_gain_m_s_v,
              0.01 * 0.226);
}

}  // namespace
}  // namespace shakelab::server

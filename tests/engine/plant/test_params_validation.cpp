// Non-physical parameters are refused with std::invalid_argument naming the value.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "engine/plant/linear_model.hpp"
#include "engine/plant/plant_model.hpp"

namespace shakelab::plant {
namespace {

TEST(PlantParamsValidation, BadValuesThrowWithTheNumber) {
  PlantParams p;
  p.structure.storeys = 9;
  try {
    (void)make_plant_model(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("storeys = 9"), std::string::npos) << e.what();
  }
  PlantParams q;
  q.hydraulic.bulk_modulus_pa = -1.0;
  EXPECT_THROW((void)make_plant_model(q), std::invalid_argument);
  PlantParams r;
  r.hydraulic.supply_pressure_pa = 0.0;
  EXPECT_THROW((void)linearize_mid_stroke(r), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::plant

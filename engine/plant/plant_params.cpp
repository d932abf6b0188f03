#include "engine/plant/plant_params.hpp"

#include <cmath>

namespace shakelab::plant {

double HydraulicParams::flow_gain() const {
  return discharge_coeff * port_gradient_m * std::sqrt(2.0 / fluid_density_kg_m3);
}

}  // namespace shakelab::plant

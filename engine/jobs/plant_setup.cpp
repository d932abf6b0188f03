#include "engine/jobs/plant_setup.hpp"

namespace shakelab::jobs {

std::function<void(io::Plant&)> start_from_rest(io::SimulationControl* simulation,
                                                io::NoiseSettings noise) {
  // Noise first, then reset: reset() reseeds from the new seed and draws the first sample's
  // noise at rest (the same state as the other order, which the server used before).
  return [simulation, noise](io::Plant& p) {
    if (simulation != nullptr) simulation->set_noise(noise);
    p.reset();
  };
}

}  // namespace shakelab::jobs

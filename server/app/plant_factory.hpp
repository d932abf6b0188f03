#pragma once
/// @file The composition root's one choice of hardware: the plant the configuration asks for,
/// and the loop that owns it. Nothing else in server/ names a concrete plant; the rest of the
/// service sees io::Plant, io::SimulationControl (a simulator only) and rt::Loop.
#include <memory>

#include "engine/io/plant.hpp"
#include "engine/io/simulation_control.hpp"
#include "engine/rt/loop.hpp"
#include "server/config/config.hpp"

namespace shakelab::server {

struct PlantParts {
  std::unique_ptr<io::Plant> plant;
  /// The same object seen as a simulator, or null for a hardware plant (simulation options in a
  /// request are then refused with 409).
  io::SimulationControl* simulation = nullptr;
};

/// Builds the configured plant (today the simulator of config "plant"). Throws
/// std::invalid_argument on bad plant parameters.
[[nodiscard]] PlantParts make_plant(const Config& config);

/// The loop settings of the service: the configured pacing and a telemetry ring of 3.3 s.
[[nodiscard]] rt::LoopConfig loop_config(const Config& config);

}  // namespace shakelab::server

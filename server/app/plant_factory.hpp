#pragma once
/// @file The composition root's one choice of hardware: the plant the configuration asks for,
/// and the loop that owns it. Nothing else in server/ names a concrete plant; the rest of the
/// service sees io::Plant, io::SimulationControl (a simulator only) and rt::Loop.
#include <memory>

#include "engine/io/link_figures.hpp"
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
  /// The same object seen as a plant with an I/O link, or null (the simulator).
  const io::LinkMonitor* link = nullptr;
  /// "simulated" | "udp": what /health and /table report (config plant.kind).
  const char* kind = "simulated";
};

/// Builds the configured plant: the simulator of config "plant", or (plant.kind "udp") a
/// UdpPlant that has completed its handshake with the I/O unit, so that a unit of another
/// version, channel count or period stops the server before any motion. Throws
/// std::invalid_argument on bad plant parameters and io::HandshakeError (a runtime_error
/// saying why) when the unit refuses or does not answer.
[[nodiscard]] PlantParts make_plant(const Config& config);

/// The loop settings of the service: the configured pacing, a telemetry ring of 3.3 s, and the
/// idle hold's valve limit, stop model (jobs::KnownPlant of config "plant") and velocity
/// crossover (config "controller").
[[nodiscard]] rt::LoopConfig loop_config(const Config& config);

}  // namespace shakelab::server

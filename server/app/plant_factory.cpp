#include "server/app/plant_factory.hpp"

#include "engine/io/simulated_plant.hpp"
#include "engine/io/udp_plant.hpp"
#include "engine/jobs/job_builder.hpp"

namespace shakelab::server {

PlantParts make_plant(const Config& config) {
  if (config.plant_io.kind == "udp") {
    auto udp = std::make_unique<io::UdpPlant>(udp_plant_config(config));
    udp->connect();
    PlantParts parts;
    parts.link = udp.get();
    parts.kind = "udp";
    parts.plant = std::move(udp);
    return parts;
  }
  auto sim = std::make_unique<io::SimulatedPlant>(config.plant);
  PlantParts parts;
  parts.simulation = sim.get();
  parts.plant = std::move(sim);
  return parts;
}

rt::LoopConfig loop_config(const Config& config) {
  rt::LoopConfig lc;
  lc.pacing = config.server.pace;
  lc.telemetry_capacity = 1u << 15;  // 3.3 s at 10 kHz
  // The idle hold is the stop's valve law: it needs this table's valve limit and plant model,
  // the data sheet's figures a job without an identification uses too, not the defaults.
  const auto known = jobs::KnownPlant::from(config.plant);
  lc.idle.model = known.stop_model();
  lc.idle.valve_limit_v = known.valve_limit_v;
  lc.idle.velocity_crossover_hz = config.controller.velocity_crossover_hz;
  return lc;
}

}  // namespace shakelab::server

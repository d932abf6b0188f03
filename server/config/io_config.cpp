#include "server/config/io_config.hpp"

#include "server/config/config.hpp"

#include <stdexcept>

namespace shakelab::server {

void apply_plant_option(Config& c, const std::string& value) {
  const std::string udp = "udp://";
  if (value == "simulated") {
    c.plant_io.kind = "simulated";
  } else if (value.rfind(udp, 0) == 0) {
    c.plant_io.kind = "udp";
    c.plant_io.udp.unit = value.substr(udp.size());
    try {
      (void)io::Endpoint::parse(c.plant_io.udp.unit);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("--plant: ") + e.what());
    }
  } else {
    throw std::runtime_error("--plant: expected simulated or udp://HOST:PORT, got " + value);
  }
}

io::ChannelMap channel_map(const Config& c) {
  return c.plant_io.channels ? *c.plant_io.channels : io::ChannelMap::from_sensors(c.plant.sensors);
}

io::UdpPlantConfig udp_plant_config(const Config& c) {
  const UdpLinkSettings& u = c.plant_io.udp;
  io::UdpPlantConfig p;
  p.unit = u.unit;
  p.local = u.local;
  p.channels = channel_map(c);
  p.dt_s = c.plant.dt_s;
  p.valve_limit_v = c.plant.hydraulic.valve_input_limit_v;
  p.mode = c.server.pace == rt::Pacing::kRealtime ? io::proto::SessionMode::kRealtime
                                                  : io::proto::SessionMode::kLockstep;
  p.unit_id = u.unit_id;
  p.max_missed = u.max_missed;
  p.reply_timeout_s = u.reply_timeout_us * 1e-6;
  p.lockstep_timeout_s = u.lockstep_timeout_ms * 1e-3;
  p.retransmit_s = u.retransmit_ms * 1e-3;
  p.handshake_timeout_s = u.handshake_timeout_ms * 1e-3;
  return p;
}

io::IoUnitConfig io_unit_config(const Config& c, io::NoiseSettings noise) {
  io::IoUnitConfig u;
  u.plant = c.plant;
  u.channels = channel_map(c);
  u.noise = noise;
  u.unit_id = c.io_unit.unit_id;
  u.watchdog_s = c.io_unit.watchdog_ms * 1e-3;
  u.ramp_s = c.io_unit.ramp_ms * 1e-3;
  u.lockstep_timeout_s = c.io_unit.lockstep_timeout_ms * 1e-3;
  return u;
}

}  // namespace shakelab::server

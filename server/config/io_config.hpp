#pragma once
/// @file Configuration of the plant's hardware side: which plant the server drives
/// ("plant.kind"), the UDP link to an I/O unit ("plant.udp"), the channel map of any hardware
/// plant ("plant.channels") and the I/O-unit emulator's own settings ("io_unit").
#include <cstdint>
#include <optional>
#include <string>

#include "engine/io/channel_map.hpp"
#include "engine/io/io_unit.hpp"
#include "engine/io/udp_plant.hpp"

namespace shakelab::server {

struct Config;

struct UdpLinkSettings {
  std::string unit = "127.0.0.1:9500";  ///< HOST:PORT of the I/O unit
  std::string local = "0.0.0.0:0";      ///< HOST:PORT the controller binds
  std::uint32_t unit_id = 0;            ///< 0: whichever unit answers
  int max_missed = 5;                   ///< consecutive missed cycles that trip `io`
  double reply_timeout_us = 60.0;       ///< realtime: wait this long for each reading
  double lockstep_timeout_ms = 2000.0;  ///< lockstep (fast pace): no reply this long = lost
  double retransmit_ms = 20.0;          ///< lockstep: resend an unanswered command
  double handshake_timeout_ms = 2000.0;
};

struct PlantIoSettings {
  std::string kind = "simulated";  ///< simulated | udp
  UdpLinkSettings udp;
  /// The channel map; absent: the simulator's sensor gains (ChannelMap::from_sensors).
  std::optional<io::ChannelMap> channels;
};

struct IoUnitSettings {
  std::uint32_t unit_id = 1;
  double watchdog_ms = 5.0;
  double ramp_ms = 100.0;
  double lockstep_timeout_ms = 1000.0;
};

/// `shakelab serve --plant`: "simulated", or "udp://HOST:PORT" (plant.kind udp, plant.udp.unit).
/// Throws std::runtime_error naming the option.
void apply_plant_option(Config& c, const std::string& value);
/// The channel map in force: plant.channels, or the one built from plant.sensors.
[[nodiscard]] io::ChannelMap channel_map(const Config& c);
/// UdpPlant's configuration: the link, the channel map, dt and valve limit of the plant, and
/// the session mode of the server's pace (fast: lockstep, realtime: realtime).
[[nodiscard]] io::UdpPlantConfig udp_plant_config(const Config& c);
/// The emulator's configuration: the plant, the channel map and io_unit, with `noise`.
[[nodiscard]] io::IoUnitConfig io_unit_config(const Config& c, io::NoiseSettings noise);

}  // namespace shakelab::server

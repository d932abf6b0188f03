// The hardware side of the config: plant.kind, plant.udp, plant.channels, io_unit, and
// `serve --plant`. Every bad value is refused naming its key.
#include <gtest/gtest.h>

#include <string>

#include "server/config/config.hpp"

namespace shakelab::server {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_config(text, "test.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(IoConfig, DefaultsAreTheSimulatorAndItsSensorGains) {
  const Config c = load_config("config/shakelab.jsonc");
  EXPECT_EQ(c.plant_io.kind, "simulated");
  const io::ChannelMap m = channel_map(c);
  ASSERT_EQ(m.size(), 8u);
  EXPECT_EQ(m[1].gain_si_per_v, c.plant.sensors.accel_gain_m_s2_v);
  const io::UdpPlantConfig u = udp_plant_config(c);
  EXPECT_EQ(u.unit, "127.0.0.1:9500");
  EXPECT_EQ(u.max_missed, 5);
  EXPECT_DOUBLE_EQ(u.reply_timeout_s, 60e-6);
  EXPECT_EQ(u.mode, io::proto::SessionMode::kLockstep);  // the default pace is fast
  EXPECT_NO_THROW(u.validate());
  const io::IoUnitConfig unit = io_unit_config(c, {true, 4});
  EXPECT_DOUBLE_EQ(unit.watchdog_s, 5e-3);
  EXPECT_DOUBLE_EQ(unit.ramp_s, 0.1);
  EXPECT_TRUE(unit.noise.enabled);
}

TEST(IoConfig, AFileSetsTheLinkTheChannelsAndTheUnit) {
  const Config c = parse_config(R"({
    "server": {"pace": "realtime"},
    "plant": {"kind": "udp",
              "udp": {"unit": "10.0.0.7:9600", "max_missed": 3, "reply_timeout_us": 40},
              "channels": [
                {"quantity": "x", "gain_si_per_v": 0.02, "offset_si": -0.001},
                {"quantity": "a", "gain_si_per_v": 9.81, "range_v": [-5, 5], "over_range": "clamp"},
                {"quantity": "spool", "gain_si_per_v": 1.8e-4},
                {"quantity": "p1", "gain_si_per_v": 4e6},
                {"quantity": "p2", "gain_si_per_v": 4e6},
                {"quantity": "ps", "gain_si_per_v": 4e6},
                {"quantity": "pr", "gain_si_per_v": 4e6},
                {"quantity": "load_cell", "gain_si_per_v": 2e4},
                {"quantity": "none"}]},
    "io_unit": {"watchdog_ms": 2, "ramp_ms": 50, "unit_id": 12}})",
                                "test.json");
  const io::UdpPlantConfig u = udp_plant_config(c);
  EXPECT_EQ(u.unit, "10.0.0.7:9600");
  EXPECT_EQ(u.max_missed, 3);
  EXPECT_EQ(u.mode, io::proto::SessionMode::kRealtime);
  ASSERT_EQ(u.channels.size(), 9u);
  EXPECT_EQ(u.channels[0].offset_si, -0.001);
  EXPECT_EQ(u.channels[1].over_range, io::OverRange::kClamp);
  EXPECT_EQ(u.channels[1].max_v, 5.0);
  EXPECT_EQ(u.channels[8].quantity, io::Quantity::kNone);
  const io::IoUnitConfig unit = io_unit_config(c, {});
  EXPECT_EQ(unit.unit_id, 12u);
  EXPECT_DOUBLE_EQ(unit.watchdog_s, 2e-3);
  EXPECT_EQ(unit.channels.size(), 9u);  // the unit emulates the same channels
}

TEST(IoConfig, BadValuesAreRefusedByName) {
  EXPECT_NE(error_of(R"({"plant": {"kind": "comedi"}})").find("plant.kind"), std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"udp": {"unit": "nohost"}}})").find("plant.udp.unit"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"udp": {"max_missed": 0}}})").find("plant.udp.max_missed"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"udp": {"max_mised": 5}}})").find("unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"channels": [{"quantity": "x", "gain_si_per_v": 1}]}})")
                .find("plant.channels: channels: no channel carries quantity \"a\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"channels": [{"quantity": "speed"}]}})")
                .find("plant.channels[0].quantity"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"channels": [{"quantity": "x", "over_range": "ignore"}]}})")
                .find("plant.channels[0].over_range"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"io_unit": {"watchdog_ms": 0}})").find("io_unit.watchdog_ms"),
            std::string::npos);
}

TEST(IoConfig, ThePlantOption) {
  Config c;
  apply_plant_option(c, "udp://127.0.0.1:9501");
  EXPECT_EQ(c.plant_io.kind, "udp");
  EXPECT_EQ(c.plant_io.udp.unit, "127.0.0.1:9501");
  apply_plant_option(c, "simulated");
  EXPECT_EQ(c.plant_io.kind, "simulated");
  EXPECT_THROW(apply_plant_option(c, "udp://127.0.0.1"), std::runtime_error);
  EXPECT_THROW(apply_plant_option(c, "tcp://127.0.0.1:1"), std::runtime_error);
}

}  // namespace
}  // namespace shakelab::server

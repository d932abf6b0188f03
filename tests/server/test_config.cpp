// The config file: defaults < file < flags; unknown keys and wrong types are refused by name.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "server/config/config.hpp"

namespace shakelab::server {
namespace {

std::string write_temp(const std::string& text) {
  char name[] = "/tmp/shakelab_cfg_XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  std::ofstream(name) << text;
  return name;
}

std::string error_of(const std::string& text) {
  const auto path = write_temp(text);
  try {
    load_config(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultFileLoadsAndEqualsTable1) {
  const auto c = load_config("config/shakelab.jsonc");
  EXPECT_EQ(c.server.bind, "127.0.0.1");
  EXPECT_EQ(c.server.port, 8080);
  EXPECT_DOUBLE_EQ(c.plant.hydraulic.area_m2, 5.9e-3);
  EXPECT_DOUBLE_EQ(c.plant.hydraulic.chamber_volume_m3, 8.86e-4);
  EXPECT_DOUBLE_EQ(c.plant.structure.storey_stiffness_n_m, 3.9478e6);
  EXPECT_DOUBLE_EQ(c.plant.sensors.noise_rms_v, 2.8e-3);
  EXPECT_EQ(c.identification.blocks, 16);
  EXPECT_DOUBLE_EQ(c.interlocks.stroke_limit_m, 0.14);
  // Issue 8: the improved controller is the default; the paper-faithful one stays selectable.
  EXPECT_EQ(c.controller.variant, control::Variant::kImproved);
}

TEST(Config, FileOverridesDefaultsAndKeepsTheRest) {
  const auto c = load_config(write_temp(
      R"({"server": {"port": 9191}, "plant": {"structure": {"storey_mass_kg": 2000}}})"));
  EXPECT_EQ(c.server.port, 9191);
  EXPECT_EQ(c.server.bind, "127.0.0.1");
  EXPECT_DOUBLE_EQ(c.plant.structure.storey_mass_kg, 2000.0);
  EXPECT_DOUBLE_EQ(c.plant.structure.table_mass_kg, 3000.0);
}

TEST(Config, UnknownKeyIsNamedWithTheFile) {
  const auto path = write_temp(R"({"plant": {"hydraulic": {"aera_m2": 1}}})");
  try {
    load_config(path);
    FAIL() << "accepted an unknown key";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("plant.hydraulic.aera_m2"), std::string::npos) << m;
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  }
}

TEST(Config, WrongTypeIsNamed) {
  const auto m = error_of(R"({"server": {"port": "8080"}})");
  EXPECT_NE(m.find("server.port"), std::string::npos) << m;
  EXPECT_NE(m.find("expected an integer"), std::string::npos) << m;
}

TEST(Config, CommentsAreAllowedAndBadJsonIsReported) {
  EXPECT_EQ(error_of("// a comment\n{\"server\": {}}"), "");
  EXPECT_NE(error_of("{\"server\": ").find("not valid JSON"), std::string::npos);
}

TEST(Config, StrokeLimitMustLieInsideTheEndStops) {
  const auto m = error_of(R"({"interlocks": {"stroke_limit_m": 0.2}})");
  EXPECT_NE(m.find("interlocks.stroke_limit_m"), std::string::npos) << m;
}

// The config holds the engine's own rt::InterlockLimits and runs its validation at start-up: a
// stop limit below the engine's gentlest planned stop (stop_accel_min_m_s2 = 1) stops start-up
// naming the key, instead of failing every job later.
TEST(Config, InterlocksAreTheEnginesOwnAndValidatedByIt) {
  EXPECT_EQ(error_of(R"({"interlocks": {"stop_accel_limit_m_s2": 3.0}})"), "");
  const auto m = error_of(R"({"interlocks": {"stop_accel_limit_m_s2": 0.5}})");
  EXPECT_NE(m.find("stop_accel_min_m_s2"), std::string::npos) << m;
  const auto c = parse_config(R"({"plant": {"hydraulic": {"valve_input_limit_v": 8.0}}})", "x");
  EXPECT_DOUBLE_EQ(c.interlocks.valve_limit_v, 8.0);  // the plant's limit, not a second copy
  EXPECT_DOUBLE_EQ(c.interlocks.velocity_limit_m_s, rt::InterlockLimits{}.velocity_limit_m_s);
}

TEST(Config, BadEnumsAndRangesAreRefused) {
  EXPECT_NE(error_of(R"({"server": {"pace": "slow"}})").find("server.pace"), std::string::npos);
  EXPECT_NE(error_of(R"({"identification": {"estimator": "h3"}})").find("estimator"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"controller": {"variant": "best"}})").find("variant"), std::string::npos);
  EXPECT_NE(error_of(R"({"plant": {"hydraulic": {"area_m2": -1}}})").find("positive"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"server": {"job_memory_budget_bytes": 1000}})")
                .find("server.job_memory_budget_bytes"),
            std::string::npos);
}

}  // namespace
}  // namespace shakelab::server

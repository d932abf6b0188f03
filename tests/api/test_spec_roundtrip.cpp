// parse -> to_json -> parse is the identity, and to_json of that is a fixed point, for every
// reference and controller kind.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "api/json_body.hpp"
#include "api/spec.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

std::string read_file(const std::string& name) {
  std::ifstream in(std::string(SHAKELAB_TEST_DATA_DIR) + "/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<json> bodies() {
  std::vector<json> out;
  out.push_back(json::parse(R"({"name": "paper-random",
    "reference": {"kind": "random", "band_hz": [1, 80], "duration_s": 20,
                  "peak_accel_m_s2": 25, "seed": 1, "window": "hann"},
    "controller": {"kind": "fl_tvc", "tvc_gains": {"kd": 1, "kv": 0.5, "ka": 0.25}},
    "acceptance": {"accel_error_rms_m_s2": 0.2, "abort_accel_error_rms_m_s2": 2.0},
    "level_db": 0})"));
  out.push_back(json::parse(R"({"name": "rms random, fl",
    "reference": {"kind": "random", "band_hz": [0.5, 120.25], "duration_s": 7.5,
                  "rms_accel_m_s2": 0.123456789012345, "seed": 18446744073709551615,
                  "window": "tukey"},
    "controller": {"kind": "fl", "variant": "improved"}, "level_db": -6.02})"));
  out.push_back(json::parse(R"({"name": "sweep", "description": "linear sweep down",
    "reference": {"kind": "sine_sweep", "f0_hz": 50, "f1_hz": 2, "duration_s": 30,
                  "amplitude_m_s2": 3.3, "sweep": "linear"},
    "controller": {"kind": "classical", "iterations": 4, "gain": 0.7}})"));
  out.push_back(json::parse(R"({"name": "samples",
    "reference": {"kind": "record", "dt_s": 0.005, "accel_m_s2": [0, 0.1, -0.30000000000000004, 1e-300],
                  "scale": 0.5},
    "controller": {"kind": "fl_tvc", "variant": "paper"}, "acceptance": {"accel_error_rms_m_s2": 1}})"));
  json at2 = json::parse(R"({"name": "el centro", "reference": {"kind": "record", "format": "at2",
    "scale": 0.4}, "controller": {"kind": "fl_tvc"}})");
  at2["reference"]["text"] = read_file("elcentro-1940-ns.at2");
  out.push_back(at2);
  out.push_back(json::parse(R"({"name": "drive playout",
    "controller": {"kind": "open_loop", "drive": {"dt_s": 1e-4, "samples_v": [0, 0.02, -0.02, 0]}}})"));
  return out;
}

TEST(SpecRoundTrip, ParseToJsonParseIsIdentity) {
  const SpecLimits limits;
  for (const auto& body : bodies()) {
    SCOPED_TRACE(body.at("name").get<std::string>());
    const SpecDocument first = parse_spec(body, limits);
    const json normal = to_json(first);
    const SpecDocument second = parse_spec(normal, limits);
    EXPECT_TRUE(first == second);
    EXPECT_EQ(to_json(second), normal);
    // Through text too, as the archive stores it: doubles must survive dump/parse.
    const SpecDocument third = parse_spec(parse_body(normal.dump()), limits);
    EXPECT_TRUE(first == third);
  }
}

TEST(SpecRoundTrip, NormalisedFormFillsDefaults) {
  const SpecLimits limits;
  const json normal = to_json(parse_spec(bodies()[5], limits));
  EXPECT_TRUE(normal.at("reference").is_null());
  EXPECT_EQ(normal.at("level_db"), 0.0);
  EXPECT_TRUE(normal.at("acceptance").at("accel_error_rms_m_s2").is_null());
  const json fl_tvc = to_json(parse_spec(bodies()[3], limits));
  EXPECT_EQ(fl_tvc.at("controller").at("tvc_gains").at("kv"), 0.5);
  EXPECT_EQ(fl_tvc.at("controller").at("velocity_crossover_hz"), 2.0);
  EXPECT_EQ(fl_tvc.at("reference").at("format"), "samples");
  const json random = to_json(parse_spec(json::parse(R"({"name": "n",
    "reference": {"kind": "random", "band_hz": [1, 2], "duration_s": 1, "peak_accel_m_s2": 1},
    "controller": {"kind": "fl"}})"),
                                         limits));
  EXPECT_EQ(random.at("reference").at("seed"), 1);
  EXPECT_EQ(random.at("reference").at("window"), "hann");
  EXPECT_EQ(random.at("controller").at("variant"), "paper");
}

TEST(SpecRoundTrip, StripBulkyReplacesSamplesByCounts) {
  const SpecLimits limits;
  const json rec = strip_bulky(to_json(parse_spec(bodies()[3], limits)));
  EXPECT_FALSE(rec.at("reference").contains("accel_m_s2"));
  EXPECT_EQ(rec.at("reference").at("samples"), 4);
  const json drive = strip_bulky(to_json(parse_spec(bodies()[5], limits)));
  EXPECT_EQ(drive.at("controller").at("drive").at("samples"), 4);
  EXPECT_FALSE(drive.at("controller").at("drive").contains("samples_v"));
  const json at2 = strip_bulky(to_json(parse_spec(bodies()[4], limits)));
  EXPECT_FALSE(at2.at("reference").contains("text"));
}

}  // namespace
}  // namespace shakelab::api

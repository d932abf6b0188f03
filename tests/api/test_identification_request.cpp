// POST /api/v1/identifications body: defaults from the settings, every validation path.
#include <gtest/gtest.h>

#include "api/identification_request.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

TEST(IdentificationRequest, EmptyBodyGivesDefaults) {
  sysid::IdentificationSettings d;
  d.blocks = 8;
  d.estimator = sysid::Estimator::kHv;
  const auto r = parse_identification_request(json(), d);
  EXPECT_EQ(r.settings.blocks, 8);
  EXPECT_EQ(r.settings.estimator, sysid::Estimator::kHv);
  EXPECT_EQ(r.settings.band_hi_hz, 100.0);
  EXPECT_FALSE(r.simulation_given);
  EXPECT_FALSE(r.simulation.noise);
  EXPECT_EQ(r.simulation.seed, 1u);
}

TEST(IdentificationRequest, ContractExampleIsRead) {
  const auto r = parse_identification_request(
      json::parse(R"({"blocks": 4, "block_duration_s": 2.5, "band_hz": [0.2, 90],
                      "amplitude_v": 0.05, "estimator": "h2", "duty_cycle": 0.75,
                      "simulation": {"noise": true, "seed": 7}})"),
      {});
  EXPECT_EQ(r.settings.blocks, 4);
  EXPECT_EQ(r.settings.block_duration_s, 2.5);
  EXPECT_EQ(r.settings.band_lo_hz, 0.2);
  EXPECT_EQ(r.settings.band_hi_hz, 90.0);
  EXPECT_EQ(r.settings.amplitude_v, 0.05);
  EXPECT_EQ(r.settings.estimator, sysid::Estimator::kH2);
  EXPECT_EQ(r.settings.duty_cycle, 0.75);
  EXPECT_TRUE(r.simulation_given);
  EXPECT_TRUE(r.simulation.noise);
  EXPECT_EQ(r.simulation.seed, 7u);
  // Normalised JSON parses back to the same request.
  const auto again = parse_identification_request(to_json(r), {});
  EXPECT_EQ(to_json(again), to_json(r));
}

TEST(IdentificationRequest, EveryInvalidFieldIsNamed) {
  const struct {
    const char* body;
    const char* field;
  } cases[] = {
      {R"({"blocks": 0})", "/blocks"},
      {R"({"blocks": 65})", "/blocks"},
      {R"({"blocks": "16"})", "/blocks"},
      {R"({"block_duration_s": 0})", "/block_duration_s"},
      {R"({"block_duration_s": 120.5})", "/block_duration_s"},
      {R"({"band_hz": [0, 100]})", "/band_hz/0"},
      {R"({"band_hz": [1, 5000]})", "/band_hz/1"},
      {R"({"band_hz": [100, 10]})", "/band_hz/1"},
      {R"({"band_hz": [1]})", "/band_hz"},
      {R"({"amplitude_v": 0})", "/amplitude_v"},
      {R"({"amplitude_v": 1.5})", "/amplitude_v"},
      {R"({"duty_cycle": 0})", "/duty_cycle"},
      {R"({"duty_cycle": 1.01})", "/duty_cycle"},
      {R"({"estimator": "h3"})", "/estimator"},
      {R"({"coherence_floor": 1})", "/coherence_floor"},
      {R"({"simulation": {"noise": 1}})", "/simulation/noise"},
      {R"({"simulation": {"seed": -2}})", "/simulation/seed"},
      {R"({"simulation": {"noisy": true}})", "/simulation/noisy"},
      {R"({"simulation": true})", "/simulation"},
      {R"({"bloks": 16})", "/bloks"},
      // Blocks long enough for the band, excited part long enough: the engine would fail.
      {R"({"block_duration_s": 1e-4})", "/block_duration_s"},
      {R"({"block_duration_s": 0.0015})", "/block_duration_s"},  // 15 samples
      {R"({"block_duration_s": 1, "band_hz": [4999, 4999.9]})", "/block_duration_s"},
      {R"({"block_duration_s": 0.05, "band_hz": [0.1, 100]})", "/block_duration_s"},  // 5 bins
      {R"({"duty_cycle": 1e-9})", "/duty_cycle"},
      {R"({"duty_cycle": 5e-5})", "/duty_cycle"},  // 10 excited samples of a 20 s block
      {R"({"estimator": "Auto"})", "/estimator"},
      {R"({"excitation": "pink"})", "/excitation"},
      {R"({"excitation": 1})", "/excitation"},
      {R"({"shaped_corner_hz": 0})", "/shaped_corner_hz"},
      {R"({"shaped_corner_hz": 5000})", "/shaped_corner_hz"},
      {R"({"shaped_corner_hz": 1e308})", "/shaped_corner_hz"},
      {R"({"rest_duration_s": -1})", "/rest_duration_s"},
      {R"({"rest_duration_s": 0.001})", "/rest_duration_s"},
      {R"({"rest_duration_s": 61})", "/rest_duration_s"},
      {R"({"rest_duration_s": "2"})", "/rest_duration_s"},
      {R"({"auto_h1_bias_threshold": 0})", "/auto_h1_bias_threshold"},
      {R"({"auto_h1_bias_threshold": 1.5})", "/auto_h1_bias_threshold"},
      {R"([1])", "/"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.body);
    EXPECT_API_ERROR(parse_identification_request(json::parse(c.body), {}), 422, c.field);
  }
  EXPECT_NO_THROW((void)parse_identification_request(
      json::parse(R"({"blocks": 64, "block_duration_s": 120, "amplitude_v": 1, "duty_cycle": 1})"),
      {}));
  // At the edges: 16 samples and 8 bins in band, 16 excited samples.
  EXPECT_NO_THROW((void)parse_identification_request(
      json::parse(R"({"block_duration_s": 0.1, "band_hz": [10, 100], "duty_cycle": 0.5})"), {}));
  EXPECT_NO_THROW((void)parse_identification_request(
      json::parse(R"({"block_duration_s": 20, "band_hz": [4999, 4999.9]})"), {}));
  EXPECT_NO_THROW(
      (void)parse_identification_request(json::parse(R"({"duty_cycle": 0.00008})"), {}));
}

TEST(IdentificationRequest, NoiseFloorEstimatorAndExcitationFields) {
  // Issue 19: auto is the engine's default estimator; shaped excitation and the rest record are
  // read, normalised and round-trip.
  EXPECT_EQ(parse_identification_request(json(), {}).settings.estimator, sysid::Estimator::kAuto);
  const auto r = parse_identification_request(
      json::parse(R"({"estimator": "auto", "excitation": "shaped", "shaped_corner_hz": 20,
                      "rest_duration_s": 0, "auto_h1_bias_threshold": 0.05})"),
      {});
  EXPECT_EQ(r.settings.estimator, sysid::Estimator::kAuto);
  EXPECT_EQ(r.settings.excitation, sysid::ExcitationKind::kShaped);
  EXPECT_EQ(r.settings.shaped_corner_hz, 20.0);
  EXPECT_EQ(r.settings.rest_duration_s, 0.0);
  EXPECT_EQ(r.settings.auto_h1_bias_threshold, 0.05);
  const json j = to_json(r);
  EXPECT_EQ(j["estimator"], "auto");
  EXPECT_EQ(j["excitation"], "shaped");
  EXPECT_EQ(to_json(parse_identification_request(j, {})), j);
}

TEST(IdentificationRequest, NyquistFollowsDt) {
  IdentificationLimits l;
  l.dt_s = 1e-3;  // Nyquist 500 Hz
  EXPECT_API_ERROR(parse_identification_request(json::parse(R"({"band_hz": [1, 600]})"), {}, l),
                   422, "/band_hz/1");
}

}  // namespace
}  // namespace shakelab::api

// POST /api/v1/runs body.
#include <gtest/gtest.h>

#include "api/run_request.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

TEST(RunRequest, MinimalAndFull) {
  const auto a = parse_run_request(json::parse(R"({"spec_id": 3})"));
  EXPECT_EQ(a.spec_id, 3);
  EXPECT_FALSE(a.identification_id);
  EXPECT_FALSE(a.simulation);
  EXPECT_FALSE(a.pace);
  const auto b = parse_run_request(json::parse(
      R"({"spec_id": 3, "identification_id": 9, "simulation": {"noise": true, "seed": 5},
          "pace": "realtime"})"));
  EXPECT_EQ(*b.identification_id, 9);
  ASSERT_TRUE(b.simulation);
  EXPECT_TRUE(b.simulation->noise);
  EXPECT_EQ(b.simulation->seed, 5u);
  EXPECT_EQ(*b.pace, rt::Pacing::kRealtime);
  EXPECT_EQ(to_json(parse_run_request(to_json(b))), to_json(b));
  // An empty simulation block still counts as given (409 on hardware).
  EXPECT_TRUE(parse_run_request(json::parse(R"({"spec_id": 1, "simulation": {}})")).simulation);
}

TEST(RunRequest, InvalidFieldsAreNamed) {
  const struct {
    const char* body;
    const char* field;
  } cases[] = {
      {R"({})", "/spec_id"},
      {R"({"spec_id": 0})", "/spec_id"},
      {R"({"spec_id": "1"})", "/spec_id"},
      {R"({"spec_id": 1.5})", "/spec_id"},
      {R"({"spec_id": 1, "identification_id": -1})", "/identification_id"},
      {R"({"spec_id": 1, "pace": "slow"})", "/pace"},
      {R"({"spec_id": 1, "pace": "Fast"})", "/pace"},  // rt::Pacing's names, exactly
      {R"({"spec_id": 1, "pace": 1})", "/pace"},
      {R"({"spec_id": 1, "simulation": {"seed": "x"}})", "/simulation/seed"},
      {R"({"spec_id": 1, "level_db": 13})", "/level_db"},  // a run's own level: [-40, 12]
      {R"({"spec_id": 1, "level_db": "0"})", "/level_db"},
      {R"(null)", "/"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.body);
    EXPECT_API_ERROR(parse_run_request(json::parse(c.body)), 422, c.field);
  }
}

}  // namespace
}  // namespace shakelab::api

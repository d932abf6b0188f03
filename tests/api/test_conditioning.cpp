// reference.conditioning of a record spec and level_db of a run request: defaults, the
// normalised form that parses back to the same spec, and every 422 with its field pointer.
#include <gtest/gtest.h>

#include "api/run_request.hpp"
#include "api/spec.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

json record_spec(json conditioning) {
  json s = json::parse(R"({"name": "rec",
    "reference": {"kind": "record", "dt_s": 0.01, "accel_m_s2": [0, 1, 0, -1, 0, 1, 0, -1, 0]},
    "controller": {"kind": "fl_tvc"}})");
  std::vector<double> a(1000);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::sin(0.1 * static_cast<double>(i));
  s["reference"]["accel_m_s2"] = a;  // 10 s
  if (!conditioning.is_null()) s["reference"]["conditioning"] = std::move(conditioning);
  return s;
}

TEST(Conditioning, DefaultsAreNoneAndTheNormalisedFormRoundTrips) {
  const SpecLimits limits;
  const auto plain = parse_spec(record_spec(nullptr), limits);
  const auto& r0 = std::get<RecordReference>(*plain.reference);
  EXPECT_EQ(r0.conditioning.mode, ConditioningMode::kNone);
  const auto s = parse_spec(record_spec(json{{"mode", "auto"}}), limits);
  const auto& r = std::get<RecordReference>(*s.reference);
  EXPECT_EQ(r.conditioning.mode, ConditioningMode::kAuto);
  EXPECT_EQ(r.conditioning.baseline, signal::Baseline::kLinear);
  EXPECT_FALSE(r.conditioning.highpass_hz.has_value());
  EXPECT_EQ(r.conditioning.taper_s, 1.0);
  const json n = to_json(s);
  EXPECT_EQ(
      n["reference"]["conditioning"],
      json::parse(R"({"mode":"auto","baseline":"linear","highpass_hz":"auto","taper_s":1.0})"));
  EXPECT_TRUE(parse_spec(n, limits) == s);
  const auto fixed = parse_spec(
      record_spec(json{
          {"mode", "auto"}, {"highpass_hz", 0.2}, {"baseline", "quadratic"}, {"taper_s", 2.5}}),
      limits);
  const auto& rf = std::get<RecordReference>(*fixed.reference);
  EXPECT_EQ(*rf.conditioning.highpass_hz, 0.2);
  EXPECT_EQ(rf.conditioning.baseline, signal::Baseline::kQuadratic);
  EXPECT_TRUE(parse_spec(to_json(fixed), limits) == fixed);
}

TEST(Conditioning, BadFieldsAreNamed) {
  const SpecLimits limits;
  const std::string c = "/reference/conditioning";
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"mode", "maybe"}}), limits), 422, c + "/mode");
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"baseline", "cubic"}}), limits), 422,
                   c + "/baseline");
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"highpass_hz", "low"}}), limits), 422,
                   c + "/highpass_hz");
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"highpass_hz", 0}}), limits), 422,
                   c + "/highpass_hz");
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"highpass_hz", 50}}), limits), 422,
                   c + "/highpass_hz");  // the record's Nyquist frequency
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"highpass_hz", 1e308}}), limits), 422,
                   c + "/highpass_hz");
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"mode", "auto"}, {"taper_s", 6}}), limits), 422,
                   c + "/taper_s");
  EXPECT_NO_THROW((void)parse_spec(record_spec(json{{"taper_s", 6}}), limits));  // mode none
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"taper_s", -1}}), limits), 422, c + "/taper_s");
  EXPECT_API_ERROR(parse_spec(record_spec(json{{"extra", 1}}), limits), 422, c + "/extra");
  EXPECT_API_ERROR(parse_spec(record_spec(json::array()), limits), 422, c);
}

TEST(RunLevel, OptionalAndBounded) {
  EXPECT_FALSE(parse_run_request(json{{"spec_id", 1}}).level_db.has_value());
  EXPECT_EQ(*parse_run_request(json{{"spec_id", 1}, {"level_db", -12}}).level_db, -12.0);
  EXPECT_EQ(to_json(parse_run_request(json{{"spec_id", 1}, {"level_db", -6}}))["level_db"], -6.0);
  EXPECT_API_ERROR(parse_run_request(json{{"spec_id", 1}, {"level_db", 13}}), 422, "/level_db");
  EXPECT_API_ERROR(parse_run_request(json{{"spec_id", 1}, {"level_db", "loud"}}), 422, "/level_db");
}

}  // namespace
}  // namespace shakelab::api

// Every validation error path of parse_spec: status 422 and the exact field pointer.
#include <cmath>

#include <gtest/gtest.h>

#include "api/spec.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

json paper_random() {
  return json::parse(R"({"name": "paper-random",
    "reference": {"kind": "random", "band_hz": [1, 80], "duration_s": 20,
                  "peak_accel_m_s2": 25, "seed": 1, "window": "hann"},
    "controller": {"kind": "fl_tvc", "tvc_gains": {"kd": 1, "kv": 0.5, "ka": 0.25}},
    "acceptance": {"accel_error_rms_m_s2": 0.2, "abort_accel_error_rms_m_s2": 2.0},
    "level_db": 0})");
}

json with(json base, const std::string& pointer, json value) {
  base[json::json_pointer(pointer)] = std::move(value);
  return base;
}

json without(json base, const std::string& parent, const std::string& key) {
  base[json::json_pointer(parent)].erase(key);
  return base;
}

const SpecLimits kLimits{};  // dt 1e-4 s -> Nyquist 5000 Hz

TEST(SpecValidation, PaperExampleIsValid) {
  const SpecDocument s = parse_spec(paper_random(), kLimits);
  EXPECT_EQ(s.name, "paper-random");
  const auto& r = std::get<RandomReference>(*s.reference);
  EXPECT_EQ(r.band_lo_hz, 1.0);
  EXPECT_EQ(r.band_hi_hz, 80.0);
  EXPECT_EQ(*r.peak_accel_m_s2, 25.0);
  EXPECT_FALSE(r.rms_accel_m_s2.has_value());
  EXPECT_EQ(s.controller.config.kind, control::ControllerKind::kFlTvc);
  EXPECT_EQ(s.controller.config.tvc.ka, 0.25);
  EXPECT_EQ(*s.acceptance.abort_accel_error_rms_m_s2, 2.0);
}

struct BadCase {
  const char* what;
  json body;
  const char* field;
};

void expect_all(const std::vector<BadCase>& cases, const SpecLimits& limits = kLimits) {
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    EXPECT_API_ERROR(parse_spec(c.body, limits), 422, c.field);
  }
}

TEST(SpecValidation, TopLevel) {
  expect_all({
      {"not an object", json::array(), "/"},
      {"unknown key", with(paper_random(), "/colour", "red"), "/colour"},
      {"name missing", without(paper_random(), "", "name"), "/name"},
      {"name blank", with(paper_random(), "/name", "  "), "/name"},
      {"name not a string", with(paper_random(), "/name", 3), "/name"},
      {"controller missing", without(paper_random(), "", "controller"), "/controller"},
      {"reference missing", without(paper_random(), "", "reference"), "/reference"},
      {"level too high", with(paper_random(), "/level_db", 12.5), "/level_db"},
      {"level too low", with(paper_random(), "/level_db", -40.1), "/level_db"},
  });
  EXPECT_NO_THROW((void)parse_spec(with(paper_random(), "/level_db", 12), kLimits));
  EXPECT_NO_THROW((void)parse_spec(with(paper_random(), "/level_db", -40), kLimits));
}

json sweep();

TEST(SpecValidation, RandomReference) {
  auto both = with(paper_random(), "/reference/rms_accel_m_s2", 5);
  auto neither = without(paper_random(), "/reference", "peak_accel_m_s2");
  expect_all({
      {"unknown kind", with(paper_random(), "/reference/kind", "chirp"), "/reference/kind"},
      {"kind missing", without(paper_random(), "/reference", "kind"), "/reference/kind"},
      {"band above Nyquist", with(paper_random(), "/reference/band_hz/1", 6000),
       "/reference/band_hz/1"},
      {"band at Nyquist", with(paper_random(), "/reference/band_hz/1", 5000),
       "/reference/band_hz/1"},
      {"band not increasing", with(paper_random(), "/reference/band_hz", {80, 1}),
       "/reference/band_hz/1"},
      {"band zero", with(paper_random(), "/reference/band_hz/0", 0), "/reference/band_hz/0"},
      {"band three numbers", with(paper_random(), "/reference/band_hz", {1, 2, 3}),
       "/reference/band_hz"},
      {"band element string", with(paper_random(), "/reference/band_hz/0", "1"),
       "/reference/band_hz/0"},
      {"duration zero", with(paper_random(), "/reference/duration_s", 0), "/reference/duration_s"},
      {"duration negative", with(paper_random(), "/reference/duration_s", -1),
       "/reference/duration_s"},
      {"duration too long", with(paper_random(), "/reference/duration_s", 600.5),
       "/reference/duration_s"},
      // Found by fuzz_spec: the engine refused to build it, without naming the field.
      {"duration of no sample", with(paper_random(), "/reference/duration_s", 1e-300),
       "/reference/duration_s"},
      {"both peak and rms", both, "/reference/rms_accel_m_s2"},
      {"neither peak nor rms", neither, "/reference/peak_accel_m_s2"},
      {"peak negative", with(paper_random(), "/reference/peak_accel_m_s2", -2),
       "/reference/peak_accel_m_s2"},
      {"window unknown", with(paper_random(), "/reference/window", "kaiser"), "/reference/window"},
      {"seed negative", with(paper_random(), "/reference/seed", -1), "/reference/seed"},
      {"unknown key of random", with(paper_random(), "/reference/f0_hz", 1), "/reference/f0_hz"},
  });
  // The Nyquist limit follows the control period.
  SpecLimits slow = kLimits;
  slow.dt_s = 1e-2;                          // Nyquist 50 Hz
  slow.default_velocity_crossover_hz = 0.5;  // within 1 % of its 100 Hz control rate
  EXPECT_API_ERROR(parse_spec(paper_random(), slow), 422, "/reference/band_hz/1");
  EXPECT_NO_THROW((void)parse_spec(with(paper_random(), "/reference/duration_s", 600), kLimits));
  // A synthesised reference must outlast its fades (the server's fade-in + fade-out).
  SpecLimits faded = kLimits;
  faded.min_played_duration_s = 0.5;
  EXPECT_API_ERROR(parse_spec(with(paper_random(), "/reference/duration_s", 0.4), faded), 422,
                   "/reference/duration_s");
  EXPECT_API_ERROR(parse_spec(with(sweep(), "/reference/duration_s", 0.4), faded), 422,
                   "/reference/duration_s");
  EXPECT_NO_THROW((void)parse_spec(with(paper_random(), "/reference/duration_s", 0.5), faded));
}

json sweep() {
  return with(paper_random(), "/reference",
              json::parse(R"({"kind": "sine_sweep", "f0_hz": 1, "f1_hz": 80,
                              "duration_s": 20, "amplitude_m_s2": 5})"));
}

TEST(SpecValidation, SineSweep) {
  EXPECT_NO_THROW((void)parse_spec(sweep(), kLimits));
  expect_all({
      {"f1 above Nyquist", with(sweep(), "/reference/f1_hz", 7000), "/reference/f1_hz"},
      {"f0 zero", with(sweep(), "/reference/f0_hz", 0), "/reference/f0_hz"},
      {"f0 equal f1", with(sweep(), "/reference/f1_hz", 1), "/reference/f1_hz"},
      {"amplitude missing", without(sweep(), "/reference", "amplitude_m_s2"),
       "/reference/amplitude_m_s2"},
      {"amplitude zero", with(sweep(), "/reference/amplitude_m_s2", 0),
       "/reference/amplitude_m_s2"},
      {"sweep law", with(sweep(), "/reference/sweep", "exp"), "/reference/sweep"},
      {"duration", with(sweep(), "/reference/duration_s", -3), "/reference/duration_s"},
  });
}

json record() {
  return with(paper_random(), "/reference", json::parse(R"({"kind": "record", "dt_s": 0.005,
                              "accel_m_s2": [0, 0.5, -0.25, 0], "scale": 1.0})"));
}

TEST(SpecValidation, RecordSamples) {
  EXPECT_NO_THROW((void)parse_spec(record(), kLimits));
  json nan_record = record();
  nan_record["reference"]["accel_m_s2"][2] = std::nan("");  // what a server-side json holds
  expect_all({
      {"NaN in record", nan_record, "/reference/accel_m_s2/2"},
      {"NaN token in record", with(record(), "/reference/accel_m_s2/1", "NaN"),
       "/reference/accel_m_s2/1"},
      {"record empty", with(record(), "/reference/accel_m_s2", json::array()),
       "/reference/accel_m_s2"},
      {"dt zero", with(record(), "/reference/dt_s", 0), "/reference/dt_s"},
      {"dt negative", with(record(), "/reference/dt_s", -0.01), "/reference/dt_s"},
      {"dt missing", without(record(), "/reference", "dt_s"), "/reference/dt_s"},
      {"scale zero", with(record(), "/reference/scale", 0), "/reference/scale"},
      {"dt absurd", with(record(), "/reference/dt_s", 1e-300), "/reference/dt_s"},
      {"dt too coarse", with(record(), "/reference/dt_s", 200.0), "/reference/dt_s"},
      {"record too long",
       with(with(record(), "/reference/dt_s", 1.0), "/reference/accel_m_s2",
            std::vector<double>(601, 0.1)),
       "/reference/accel_m_s2"},
      {"too few samples", with(record(), "/reference/accel_m_s2", {0.1, 0.2, 0.1}),
       "/reference/accel_m_s2"},
      {"scale overflows",
       with(with(record(), "/reference/accel_m_s2", {0, 1e308, 0, 0}), "/reference/scale", 10.0),
       "/reference/scale"},
      {"text without format", with(record(), "/reference/text", "x"), "/reference/format"},
      {"text in samples format",
       with(with(record(), "/reference/format", "samples"), "/reference/text", "x"),
       "/reference/text"},
      {"unknown format", with(record(), "/reference/format", "csv"), "/reference/format"},
  });
}

TEST(SpecValidation, RecordAt2) {
  json at2 = with(paper_random(), "/reference", {{"kind", "record"}, {"format", "at2"}});
  at2["reference"]["text"] =
      "PEER NGA STRONG MOTION DATABASE RECORD\nx\nACCELERATION TIME SERIES IN UNITS OF G\n"
      "NPTS=      3, DT=   .0100 SEC\n 0.1 0.2\n";  // one value short
  auto err = testing::api_error_of([&] { (void)parse_spec(at2, kLimits); });
  ASSERT_TRUE(err);
  EXPECT_EQ(err->status(), 422);
  EXPECT_EQ(err->problem().errors.at(0).field, "/reference/text");
  EXPECT_NE(err->problem().detail.find("line 5"), std::string::npos) << err->what();
  EXPECT_API_ERROR(parse_spec(without(at2, "/reference", "text"), kLimits), 422, "/reference/text");
  EXPECT_API_ERROR(parse_spec(with(at2, "/reference/dt_s", 0.01), kLimits), 422, "/reference/dt_s");
}

TEST(SpecValidation, Controllers) {
  auto ctl = [](const char* text) {
    return with(paper_random(), "/controller", json::parse(text));
  };
  expect_all({
      {"unknown kind", ctl(R"({"kind": "pid"})"), "/controller/kind"},
      {"kind missing", ctl(R"({"variant": "paper"})"), "/controller/kind"},
      {"variant unknown", ctl(R"({"kind": "fl", "variant": "best"})"), "/controller/variant"},
      {"negative kd", ctl(R"({"kind": "fl_tvc", "tvc_gains": {"kd": -1}})"),
       "/controller/tvc_gains/kd"},
      {"negative ka", ctl(R"({"kind": "fl_tvc", "tvc_gains": {"ka": -0.1}})"),
       "/controller/tvc_gains/ka"},
      {"unknown gain", ctl(R"({"kind": "fl_tvc", "tvc_gains": {"kp": 1}})"),
       "/controller/tvc_gains/kp"},
      {"gains on fl", ctl(R"({"kind": "fl", "tvc_gains": {"kd": 1}})"), "/controller/tvc_gains"},
      {"iterations 0", ctl(R"({"kind": "classical", "iterations": 0})"), "/controller/iterations"},
      {"iterations 21", ctl(R"({"kind": "classical", "iterations": 21})"),
       "/controller/iterations"},
      {"iterations fractional", ctl(R"({"kind": "classical", "iterations": 1.5})"),
       "/controller/iterations"},
      {"gain 0", ctl(R"({"kind": "classical", "gain": 0})"), "/controller/gain"},
      {"gain above 2", ctl(R"({"kind": "classical", "gain": 2.01})"), "/controller/gain"},
      {"open loop without drive", ctl(R"({"kind": "open_loop"})"), "/controller/drive"},
      {"open loop beyond valve",
       ctl(R"({"kind": "open_loop", "drive": {"dt_s": 1e-4, "samples_v": [0, 9.9, 10.5, 0]}})"),
       "/controller/drive/samples_v/2"},
      {"open loop too short",
       ctl(R"({"kind": "open_loop", "drive": {"dt_s": 1e-4, "samples_v": [0, 1]}})"),
       "/controller/drive/samples_v"},
      {"open loop dt absurd",
       ctl(R"({"kind": "open_loop", "drive": {"dt_s": 1e-300, "samples_v": [0, 1, 1, 0]}})"),
       "/controller/drive/dt_s"},
      {"gain 2 diverges", ctl(R"({"kind": "classical", "gain": 2})"), "/controller/gain"},
      {"kd absurd", ctl(R"({"kind": "fl_tvc", "tvc_gains": {"kd": 1e308}})"),
       "/controller/tvc_gains/kd"},
      {"crossover beyond 1 % of the rate",
       ctl(R"({"kind": "fl_tvc", "velocity_crossover_hz": 1000})"),
       "/controller/velocity_crossover_hz"},
      {"open loop empty", ctl(R"({"kind": "open_loop", "drive": {"dt_s": 1e-4, "samples_v": []}})"),
       "/controller/drive/samples_v"},
      {"open loop dt", ctl(R"({"kind": "open_loop", "drive": {"dt_s": 0, "samples_v": [0]}})"),
       "/controller/drive/dt_s"},
  });
  const auto ok =
      parse_spec(ctl(R"({"kind": "classical", "iterations": 20, "gain": 1.99})"), kLimits);
  EXPECT_EQ(ok.controller.config.classical_iterations, 20);
  EXPECT_EQ(ok.controller.config.classical_gain, 1.99);
}

TEST(SpecValidation, IfShaping) {
  // Issue 19: the improved variant's IF shaping is exposed, range-checked and named.
  auto ctl = [](const char* text) {
    return with(paper_random(), "/controller", json::parse(text));
  };
  const char* p = "/controller/if_shaping";
  expect_all({
      {"not an object", ctl(R"({"kind": "fl_tvc", "variant": "improved", "if_shaping": 1})"), p},
      {"unknown key",
       ctl(R"({"kind": "fl_tvc", "variant": "improved", "if_shaping": {"width": 1}})"),
       "/controller/if_shaping/width"},
      {"half-width above 0.5", ctl(R"({"kind": "fl_tvc", "variant": "improved",
               "if_shaping": {"smoothing_rel_halfwidth": 0.6}})"),
       "/controller/if_shaping/smoothing_rel_halfwidth"},
      {"negative advance",
       ctl(R"({"kind": "fl", "variant": "improved", "if_shaping": {"advance_samples": -1}})"),
       "/controller/if_shaping/advance_samples"},
      {"huge advance",
       ctl(R"({"kind": "fl", "variant": "improved", "if_shaping": {"advance_samples": 1e308}})"),
       "/controller/if_shaping/advance_samples"},
      {"from above Nyquist", ctl(R"({"kind": "fl_tvc", "variant": "improved",
               "if_shaping": {"smoothing_from_hz": 6000}})"),
       "/controller/if_shaping/smoothing_from_hz"},
      {"fit order 1",
       ctl(R"({"kind": "fl_tvc", "variant": "improved", "if_shaping": {"fit_order": 1}})"),
       "/controller/if_shaping/fit_order"},
      {"weighting not bool", ctl(R"({"kind": "fl_tvc", "variant": "improved",
               "if_shaping": {"coherence_weighted": "yes"}})"),
       "/controller/if_shaping/coherence_weighted"},
      {"f2 velocity not bool", ctl(R"({"kind": "fl_tvc", "variant": "improved",
               "if_shaping": {"f2_reference_velocity": 1}})"),
       "/controller/if_shaping/f2_reference_velocity"},
      {"paper variant", ctl(R"({"kind": "fl_tvc", "variant": "paper", "if_shaping": {}})"), p},
      {"classical", ctl(R"({"kind": "classical", "if_shaping": {}})"), p},
  });
  SpecLimits l = kLimits;
  l.default_if_shaping.smoothing_rel_halfwidth = 0.05;
  const auto s = parse_spec(ctl(R"({"kind": "fl_tvc", "variant": "improved",
                                     "if_shaping": {"smoothing_from_hz": 30, "fit_order": 2,
                                                    "f2_reference_velocity": false}})"),
                            l);
  const auto& f = s.controller.config.if_shaping;
  EXPECT_EQ(f.smoothing_from_hz, 30.0);
  EXPECT_EQ(f.fit_order, 2);
  EXPECT_EQ(f.smoothing_rel_halfwidth, 0.05);  // the configured default where not given
  EXPECT_FALSE(f.f2_reference_velocity);
  EXPECT_TRUE(control::IfShaping{}.f2_reference_velocity);  // the default
  const json j = to_json(s);
  EXPECT_EQ(j["controller"]["if_shaping"]["smoothing_from_hz"], 30.0);
  EXPECT_EQ(j["controller"]["if_shaping"]["f2_reference_velocity"], false);
  EXPECT_TRUE(parse_spec(j, l) == s);
}

TEST(SpecValidation, OpenLoopMakesReferenceOptional) {
  json body = without(paper_random(), "", "reference");
  body["controller"] = json::parse(R"({"kind": "open_loop",
                                       "drive": {"dt_s": 1e-4, "samples_v": [0, 0.01, -10, 0]}})");
  const auto s = parse_spec(body, kLimits);
  EXPECT_FALSE(s.reference.has_value());
  EXPECT_EQ(s.controller.drive.samples_v.size(), 4u);
}

TEST(SpecValidation, Acceptance) {
  expect_all({
      {"acceptance negative", with(paper_random(), "/acceptance/accel_error_rms_m_s2", -0.2),
       "/acceptance/accel_error_rms_m_s2"},
      {"abort below acceptance",
       with(paper_random(), "/acceptance/abort_accel_error_rms_m_s2", 0.1),
       "/acceptance/abort_accel_error_rms_m_s2"},
      {"unknown acceptance key", with(paper_random(), "/acceptance/peak", 1), "/acceptance/peak"},
  });
}

TEST(SpecValidation, DefaultsComeFromLimits) {
  SpecLimits l = kLimits;
  l.default_variant = control::Variant::kImproved;
  l.default_tvc_gains = {2.0, 1.0, 0.5};
  json body = with(paper_random(), "/controller", {{"kind", "fl_tvc"}});
  const auto s = parse_spec(body, l);
  EXPECT_EQ(s.controller.config.variant, control::Variant::kImproved);
  EXPECT_EQ(s.controller.config.tvc.kd, 2.0);
  EXPECT_EQ(s.controller.config.tvc.ka, 0.5);
}

TEST(SpecPhysics, StrokeBeyondLimitNamesReferenceAndFactor) {
  const auto spec = parse_spec(record(), kLimits);
  ReferenceSummary sum;
  sum.peak_displacement_m = 0.28;  // twice the 0.14 m limit
  sum.peak_velocity_m_s = 0.5;
  auto err = testing::api_error_of([&] { check_reference_physics(spec, sum, kLimits); });
  ASSERT_TRUE(err);
  EXPECT_EQ(err->status(), 422);
  EXPECT_EQ(err->problem().errors.at(0).field, "/reference");
  EXPECT_NE(err->problem().detail.find("scale it by at most 0.5"), std::string::npos)
      << err->what();
  sum.peak_displacement_m = 0.13;
  EXPECT_NO_THROW(check_reference_physics(spec, sum, kLimits));
  sum.peak_velocity_m_s = 1.3;
  EXPECT_API_ERROR(check_reference_physics(spec, sum, kLimits), 422, "/reference");
}

TEST(SpecPhysics, LevelThatPushesOverTheStrokeIsNamed) {
  const auto spec = parse_spec(with(record(), "/level_db", 6), kLimits);
  ReferenceSummary sum;
  sum.peak_displacement_m = 0.1 * level_gain(6);  // 0.1 m at 0 dB fits, 0.2 m does not
  EXPECT_API_ERROR(check_reference_physics(spec, sum, kLimits), 422, "/level_db");
}

TEST(SpecPhysics, NonFiniteShortAndImpossibleReferencesAreRefused) {
  const auto spec = parse_spec(record(), kLimits);
  SpecLimits l = kLimits;
  l.min_played_duration_s = 0.5;
  l.max_accel_m_s2 = 53.6;
  ReferenceSummary ok;
  ok.duration_s = 2.0;
  ok.peak_accel_m_s2 = 25.0;
  EXPECT_NO_THROW(check_reference_physics(spec, ok, l));
  using Spoil = void (*)(ReferenceSummary&);
  for (Spoil bad : {+[](ReferenceSummary& s) { s.peak_accel_m_s2 = std::nan(""); },
                    +[](ReferenceSummary& s) { s.peak_displacement_m = INFINITY; },
                    +[](ReferenceSummary& s) { s.rms_accel_m_s2 = INFINITY; },
                    +[](ReferenceSummary& s) { s.duration_s = 0.3; },
                    +[](ReferenceSummary& s) { s.peak_accel_m_s2 = 60.0; }}) {
    ReferenceSummary s = ok;
    bad(s);
    EXPECT_API_ERROR(check_reference_physics(spec, s, l), 422, "/reference");
  }
  // A NaN sample does not hide behind the peak: the summary says so.
  const auto nan_sum = summarize_reference(0.01, {1.0, std::nan(""), 2.0}, {}, {});
  EXPECT_FALSE(std::isfinite(nan_sum.peak_accel_m_s2));
  EXPECT_API_ERROR(check_reference_physics(spec, nan_sum, l), 422, "/reference");
}

TEST(SpecPhysics, SummaryOfHistories) {
  const std::vector<double> a = {3, -4, 0, 0};
  const std::vector<double> v = {0.1, -0.3, 0.2, 0};
  const std::vector<double> x = {0, 0.01, -0.02, 0};
  const auto s = summarize_reference(0.01, a, v, x);
  EXPECT_EQ(s.samples, 4u);
  EXPECT_DOUBLE_EQ(s.duration_s, 0.04);
  EXPECT_DOUBLE_EQ(s.peak_accel_m_s2, 4.0);
  EXPECT_DOUBLE_EQ(s.rms_accel_m_s2, 2.5);  // sqrt(25/4)
  EXPECT_DOUBLE_EQ(s.peak_velocity_m_s, 0.3);
  EXPECT_DOUBLE_EQ(s.peak_displacement_m, 0.02);
  EXPECT_THROW((void)summarize_reference(0.01, a, {1.0}, x), std::invalid_argument);
  EXPECT_NEAR(level_gain(-20), 0.1, 1e-15);
}

}  // namespace
}  // namespace shakelab::api

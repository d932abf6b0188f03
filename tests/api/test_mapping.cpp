// Response mapping: views -> JSON, frf, signals JSON/CSV, query parsing, telemetry messages.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "api/mapping.hpp"
#include "api/run_outcome.hpp"
#include "api/spec.hpp"
#include "api_test_util.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

SignalSet ramp_set(std::size_t n) {
  SignalSet s;
  s.dt_s = 1e-4;
  std::vector<double> a(n), aref(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = 0.1 * static_cast<double>(i);
    aref[i] = -1.0 / 3.0 * static_cast<double>(i);
  }
  s.signals = {{"aref", aref}, {"a", a}};
  return s;
}

TEST(Signals, JsonDecimatesAndScalesDt) {
  const auto j = signals_to_json(ramp_set(10), {"a", "t"}, 3);
  EXPECT_DOUBLE_EQ(j.at("dt_s").get<double>(), 3e-4);
  EXPECT_EQ(j.at("samples"), 4);  // samples 0, 3, 6, 9
  const auto a = j.at("signals").at("a").get<std::vector<double>>();
  ASSERT_EQ(a.size(), 4u);
  EXPECT_DOUBLE_EQ(a[3], 0.1 * 9);
  EXPECT_DOUBLE_EQ(j.at("signals").at("t")[2].get<double>(), 6e-4);
  EXPECT_FALSE(j.at("signals").contains("aref"));
  EXPECT_EQ(j.at("names"), json({"a", "t"}));
}

TEST(Signals, CsvHeaderAndExactValues) {
  const std::string csv = signals_to_csv(ramp_set(5), {"aref", "a"}, 2);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,aref,a");
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 3u);  // samples 0, 2, 4
  // %.17g round-trips: the value read back equals the stored double exactly.
  const auto comma1 = rows[1].find(',');
  const auto comma2 = rows[1].find(',', comma1 + 1);
  EXPECT_EQ(std::stod(rows[1].substr(comma1 + 1, comma2 - comma1 - 1)), -1.0 / 3.0 * 2);
  EXPECT_EQ(std::stod(rows[1].substr(0, comma1)), 1e-4 * 2);
}

TEST(Signals, BadInputsThrow) {
  SignalSet s = ramp_set(4);
  s.signals.push_back({"x", {1.0}});
  EXPECT_THROW((void)signals_to_json(s, {"a"}, 1), std::invalid_argument);
  EXPECT_THROW((void)signals_to_json(ramp_set(4), {"a"}, 0), std::invalid_argument);
  EXPECT_THROW((void)signals_to_csv(ramp_set(4), {"zz"}, 1), std::invalid_argument);
}

TEST(Queries, ListEnvelope) {
  const Pagination p{20, 40};
  const auto list = list_to_json(json::array({1, 2}), 7, p);
  EXPECT_EQ(list.at("total"), 7);
  EXPECT_EQ(list.at("items").size(), 2u);
  EXPECT_EQ(list.at("limit"), 20);
  EXPECT_EQ(list.at("offset"), 40);
}

TEST(Frf, ReImArraysDecimated) {
  sysid::FrequencyResponse f;
  for (int i = 0; i < 5; ++i) {
    f.freq_hz.push_back(0.5 * i);
    f.af.emplace_back(i, -i);
    f.frf.emplace_back(2 * i, 1);
    f.inv.emplace_back(0, i);
    f.coherence.push_back(0.1 * i);
  }
  const auto j = frf_to_json(f, {}, 2);
  EXPECT_EQ(j.at("freq_hz"), json({0.0, 1.0, 2.0}));
  EXPECT_EQ(j.at("af").at("re"), json({0.0, 2.0, 4.0}));
  EXPECT_EQ(j.at("af").at("im"), json({-0.0, -2.0, -4.0}));
  EXPECT_EQ(j.at("if").at("im"), json({0.0, 2.0, 4.0}));
  EXPECT_EQ(j.at("coherence").size(), 3u);
  EXPECT_TRUE(j.at("voltage_frf").is_null());
  EXPECT_EQ(j.at("units").at("if"), "(N/s)/(m/s^2)");
  const auto jv = frf_to_json(f, f, 1);
  EXPECT_EQ(jv.at("voltage_frf").at("re").size(), 5u);
  EXPECT_THROW((void)frf_to_json(f, {}, 0), std::invalid_argument);
}

// The engine's figures serialised directly, under the contract's names (no view struct).
TEST(Views, RunMetricsAndIdentificationCarryContractNames) {
  jobs::RunMetrics m;
  m.accel_error_rms_m_s2 = 0.123;
  m.bands = {{1, 10, 0.05}};
  m.record.peak_accel_m_s2 = std::nan("");  // a lost accelerometer: not known, null
  m.reference_reason = "faded in";
  auto j = to_json(m);
  EXPECT_EQ(j.at("accel_error_rms_m_s2"), 0.123);
  EXPECT_EQ(j.at("band_rms_error_m_s2")[0].at("band_hz"), json({1.0, 10.0}));
  EXPECT_EQ(j.at("band_rms_error_m_s2")[0].at("rms_m_s2"), 0.05);
  EXPECT_TRUE(j.at("accel_error_rms_true_m_s2").is_null());  // hardware: no truth
  EXPECT_TRUE(j.at("acceptance_passed").is_null());          // until the verdict is added
  EXPECT_TRUE(j.at("record").at("peak_accel_m_s2").is_null());
  EXPECT_TRUE(j.at("stop").is_null());  // completed
  EXPECT_EQ(j.at("reference_reason"), "faded in");
  jobs::Verdict verdict;
  verdict.passed = false;
  verdict.reasons = {"rms too high"};
  add_outcome(j, verdict);
  EXPECT_EQ(j.at("acceptance_passed"), false);
  EXPECT_EQ(j.at("acceptance").at("reasons"), json({"rms too high"}));

  // An identification's results serialise the engine's types.
  sysid::HydraulicEstimate h;
  h.flow_gain = 1.9797e-3;
  h.condition_number = 12.5;
  h.fit_residual_rel = 0.01;
  sysid::IdentificationQuality q;
  q.min_coherence_in_band = 0.9;
  q.mean_coherence_in_band = 0.98;
  q.band_lo_hz = 0.1;
  q.band_hi_hz = 100;
  q.low_coherence_bins = 2;
  // Table 2: 1.9797e-3 x 1.8 mm = 3.5635e-6.
  EXPECT_NEAR(to_json(h).at("flow_gain_normalised").get<double>(), 3.5635e-6, 1e-10);
  const auto jq = identification_quality_json(q, &h);
  EXPECT_EQ(jq.at("min_coherence_in_band"), 0.9);
  EXPECT_EQ(jq.at("low_coherence_bins"), 2);
  EXPECT_EQ(jq.at("condition_number"), 12.5);
  EXPECT_EQ(jq.at("fit_residual_rel"), 0.01);
  EXPECT_EQ(jq.at("band_hz"), json({0.1, 100.0}));
  EXPECT_EQ(jq.at("estimator"), "h1");  // quality_details_json's part
  EXPECT_TRUE(identification_quality_json(q, nullptr).at("condition_number").is_null());
}

TEST(Views, TableAndSpec) {
  TableView t;
  EXPECT_TRUE(to_json(t).at("current_job").is_null());
  t.state = "running";
  t.current_job = CurrentJobView{{rt::JobKind::kRun, 3}, 0.5, 10.0};
  t.loop = rt::LoopStatsSnapshot{};
  t.loop->overruns = 2;
  t.loop->compute.p99_s = 12.5e-6;
  const auto j = to_json(t);
  EXPECT_EQ(j.at("current_job").at("type"), "run");
  EXPECT_EQ(j.at("current_job").at("progress"), 0.5);
  EXPECT_EQ(j.at("loop").at("overruns"), 2);
  EXPECT_DOUBLE_EQ(j.at("loop").at("compute_us").at("p99").get<double>(), 12.5);  // us
  EXPECT_EQ(j.at("loop").at("paced_cycles"), 0);
  // A spec listing leaves out a record's samples and says how many there are.
  const json spec = {{"reference", {{"kind", "record"}, {"accel_m_s2", {1, 2, 3}}}}};
  EXPECT_EQ(strip_bulky(spec).at("reference").at("samples"), 3);
  EXPECT_FALSE(strip_bulky(spec).at("reference").contains("accel_m_s2"));
}

TEST(Telemetry, MessagesAndClientRate) {
  EXPECT_EQ(to_json(JobRef{rt::JobKind::kIdentification, 2}).at("type"), "identification");
  EXPECT_EQ(telemetry_hello(1000, 25).at("type"), "hello");
  EXPECT_TRUE(telemetry_state("idle", std::nullopt).at("job").is_null());
  TelemetryEventView e{"interlock_trip", JobRef{rt::JobKind::kRun, 2}, "stroke", "x = 0.141 m",
                       3.2};
  EXPECT_EQ(telemetry_event(e).at("reason"), "stroke");
  EXPECT_EQ(parse_telemetry_client_message(R"({"rate_hz": 500})", 1000), 500);
  EXPECT_API_ERROR(parse_telemetry_client_message(R"({"rate_hz": 2000})", 1000), 422, "/rate_hz");
  EXPECT_API_ERROR(parse_telemetry_client_message(R"({"rate": 5})", 1000), 422, "/rate");
  EXPECT_API_ERROR(parse_telemetry_client_message("{", 1000), 400, "/");
}

}  // namespace
}  // namespace shakelab::api

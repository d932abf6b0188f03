// The Section 4 experiment, shortened (2 identification blocks, 2 s reference): a fixed seed
// gives bit-identical numbers twice; every figure is finite; runs that are stopped are
// stopped by the stroke interlock inside the end stops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/experiments/paper_section4.hpp"

namespace shakelab::experiments {
namespace {

// Improved fl_tvc on the short case measured 0.043 m/s^2 (paper variant 0.222); a factor ~2.
constexpr double kImprovedNoiseFreeBound = 0.08;

Section4Options short_options() {
  Section4Options o;
  o.identification.blocks = 2;
  o.reference.duration_s = 2.0;
  o.keep_histories = false;
  o.base_seed = 42;
  return o;
}

const Section4Result& first_run() {
  static const Section4Result r = run_paper_section4(short_options());
  return r;
}

TEST(PaperSection4, SameSeedSameNumbers) {
  const Section4Result& a = first_run();
  const Section4Result b = run_paper_section4(short_options());
  ASSERT_EQ(a.scenarios.size(), 6u);
  ASSERT_EQ(a.scenarios.size(), b.scenarios.size());
  for (std::size_t i = 0; i < a.scenarios.size(); ++i) {
    EXPECT_EQ(a.scenarios[i].accel_error_rms_m_s2, b.scenarios[i].accel_error_rms_m_s2)
        << a.scenarios[i].name;
    EXPECT_EQ(a.scenarios[i].stop_time_s, b.scenarios[i].stop_time_s) << a.scenarios[i].name;
  }
  for (std::size_t i = 0; i < a.noisy.hydraulics.size(); ++i) {
    EXPECT_EQ(a.noisy.hydraulics[i].identified, b.noisy.hydraulics[i].identified)
        << a.noisy.hydraulics[i].name;
  }
  EXPECT_EQ(a.reference.peak_displacement_m, b.reference.peak_displacement_m);
}

TEST(PaperSection4, FiguresFiniteAndStopsInsideTheStroke) {
  const Section4Options o = short_options();
  const Section4Result& r = first_run();
  EXPECT_NEAR(r.reference.peak_accel_m_s2, 25.0, 1e-9);
  for (const auto& s : r.scenarios) {
    ASSERT_EQ(s.accel_error_rms_m_s2.size(), 1u);
    EXPECT_TRUE(std::isfinite(s.accel_error_rms_m_s2[0])) << s.name;
    EXPECT_LT(s.peak_displacement_m[0], o.plant.hydraulic.end_stop_m()) << s.name;
    if (s.status[0] == RunStatus::kAborted) {
      EXPECT_EQ(s.abort_reason[0], "stroke_limit") << s.name;
      EXPECT_LT(s.stop_time_s[0], o.reference.duration_s) << s.name;
    } else {
      EXPECT_NEAR(s.stop_time_s[0], o.reference.duration_s, 1e-9) << s.name;
    }
  }
  // With the TVC the table follows the reference to the end.
  for (const auto& s : r.scenarios)
    if (s.name.rfind("fl_tvc", 0) == 0) EXPECT_EQ(s.status[0], RunStatus::kCompleted) << s.name;
}

TEST(PaperSection4, ImprovedVariantBeatsThePaperVariantOnTheShortCase) {
  const Section4Result& r = first_run();
  ASSERT_EQ(r.improved_scenarios.size(), 7u);
  auto err = [](const std::vector<ScenarioOutcome>& v, const char* name) {
    for (const auto& s : v)
      if (s.name == name) return s.accel_error_rms_m_s2.at(0);
    ADD_FAILURE() << name;
    return 0.0;
  };
  for (const char* n : {"fl_tvc", "fl_tvc_noise", "fl_tvc_noise_high_gains"}) {
    std::printf("%s: paper variant %.4f, improved %.4f m/s^2\n", n, err(r.scenarios, n),
                err(r.improved_scenarios, n));
  }
  // Noise-free: deterministic. On this short case (2 s, 2 identification blocks, so the IF is
  // coarser than Section 4's) the improved error is ~1/5 of the paper variant's; the bound
  // and the ratio 0.3 leave room without letting a regression to the paper's level pass.
  EXPECT_LT(err(r.improved_scenarios, "fl_tvc"), kImprovedNoiseFreeBound);
  EXPECT_LT(err(r.improved_scenarios, "fl_tvc"), 0.3 * err(r.scenarios, "fl_tvc"));
  EXPECT_LT(err(r.improved_scenarios, "fl_tvc_noise"), err(r.scenarios, "fl_tvc_noise"));
  for (const auto& s : r.improved_scenarios)
    if (s.name.rfind("fl_tvc", 0) == 0) EXPECT_EQ(s.status[0], RunStatus::kCompleted) << s.name;
}

TEST(PaperSection4, RejectsBadOptions) {
  Section4Options o = short_options();
  o.stroke_limit_m = 0.2;  // beyond the end stops at 0.1502 m
  EXPECT_THROW((void)run_paper_section4(o), std::invalid_argument);
  o = short_options();
  o.seeds = 0;
  EXPECT_THROW((void)run_paper_section4(o), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::experiments

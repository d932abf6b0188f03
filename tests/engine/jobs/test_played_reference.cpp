// Issue 19: a reference that already starts and ends at rest is played as given; any other is
// faded rest-to-rest (displacement faded, acceleration derived); a run reports its error against
// the reference as given as well as against the one played, and their difference.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/experiments/paper_section4.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/reference.hpp"

namespace shakelab::jobs {
namespace {

constexpr double kDt = 1e-4;

TEST(PlayedReference, RestToRestReferenceIsPlayedUnmodified) {
  // The paper's reference: Hann-windowed, so it starts and ends at rest.
  signal::RandomReferenceSpec spec;
  spec.duration_s = 4.0;
  const auto a = signal::random_reference(spec);
  const auto p = played_reference(a, kDt, 0.25, 0.25, 0.01, 0.5, 100.0);
  EXPECT_TRUE(p.as_given) << p.reason;
  EXPECT_EQ(p.a_m_s2, a);  // bit for bit
  EXPECT_EQ(p.fade_s, 0.0);
  EXPECT_LT(p.end_accel_rel, 1e-12);
  EXPECT_LT(p.end_velocity_rel, 0.01);
  // It ends displaced (its first moment is not zero): at rest, but not where it started. That
  // is a position, not motion, and is reported, not faded.
  EXPECT_GT(p.end_displacement_rel, 0.05);
  EXPECT_NE(p.reason.find("played as given"), std::string::npos);
}

TEST(PlayedReference, SweepWithItsOwnTapersIsPlayedAsGiven) {
  // The robustness table's 1-80 Hz log sweep (0.5 s raised-cosine tapers): a and v rest at its
  // ends within the default tolerance (v ends at 1.0 % of its peak: the half-cycle start).
  const auto a = experiments::robustness_reference(1, 20.0, kDt, 1);
  const RunInputs defaults;
  const auto p = played_reference(a, kDt, 0.25, 0.25, defaults.rest_tolerance, 0.1, 4500.0);
  EXPECT_TRUE(p.as_given) << p.reason;
  EXPECT_GT(p.end_velocity_rel, 0.005);
  EXPECT_LT(p.end_velocity_rel, defaults.rest_tolerance);
  // With a 0.5 % tolerance it is faded: changed inside the two 0.25 s tapers only, and then at
  // rest at both ends.
  const auto f = played_reference(a, kDt, 0.25, 0.25, 0.005, 0.1, 4500.0);
  ASSERT_FALSE(f.as_given);
  for (std::size_t i = 2501; i + 2501 < a.size(); ++i) ASSERT_NEAR(f.a_m_s2[i], a[i], 1e-9) << i;
  const auto em = signal::end_motion(f.a_m_s2, kDt);
  EXPECT_LT(em.velocity_rel, 1e-6);
}

TEST(PlayedReference, OtherReferenceIsFadedRestToRest) {
  // 2 Hz sine for 2.1 s: starts at a = 0 but ends moving (v != 0) and away from the start.
  const std::size_t n = 21001;
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = 5.0 * std::sin(2.0 * std::numbers::pi * 2.0 * static_cast<double>(i) * kDt);
  }
  const auto p = played_reference(a, kDt, 0.25, 0.25, 0.01, 0.1, 4000.0);
  ASSERT_FALSE(p.as_given) << p.reason;
  EXPECT_GT(p.end_velocity_rel, 0.01);
  EXPECT_EQ(p.fade_s, 0.25);
  EXPECT_NE(p.reason.find("faded rest-to-rest"), std::string::npos);
  // The played one is at rest at both ends in acceleration, velocity and displacement ...
  const auto em = signal::end_motion(p.a_m_s2, kDt);
  EXPECT_LT(em.velocity_rel, 1e-6);
  EXPECT_LT(em.displacement_rel, 1e-6);
  EXPECT_NEAR(p.a_m_s2.front(), 0.0, 1e-9);
  EXPECT_NEAR(p.a_m_s2.back(), 0.0, 1e-6);
  // ... and the given one between the fades.
  for (std::size_t i = 2600; i + 2600 < n; ++i) ASSERT_NEAR(p.a_m_s2[i], a[i], 1e-9) << i;
  // A fade of the acceleration alone (the old envelope) would leave the table moving:
  EXPECT_GT(signal::end_motion(a, kDt).velocity_rel, 0.05);
}

TEST(PlayedReference, FadesOffOrLooseToleranceKeepTheReference) {
  std::vector<double> a(5001, 1.0);  // a constant push: far from rest at its ends
  EXPECT_TRUE(played_reference(a, kDt, 0.0, 0.0, 0.01, 0.1, 4000.0).as_given);
  EXPECT_TRUE(played_reference(a, kDt, 0.25, 0.25, 1.0, 0.1, 4000.0).as_given);
  const auto p = played_reference(a, kDt, 0.25, 0.1, 0.01, 0.1, 4000.0);
  EXPECT_FALSE(p.as_given);
  EXPECT_EQ(p.fade_s, 0.25);  // one taper at both ends: the larger fade
  // A record shorter than two fades gets tapers of half its length.
  EXPECT_NEAR(
      played_reference(std::vector<double>(101, 1.0), kDt, 0.25, 0.25, 0.01, 1.0, 4000.0).fade_s,
      0.005, 1e-12);
  EXPECT_THROW((void)played_reference({}, kDt, 0.25, 0.25, 0.01, 0.1, 4000.0),
               std::invalid_argument);
  EXPECT_THROW((void)played_reference(a, kDt, -1.0, 0.25, 0.01, 0.1, 4000.0),
               std::invalid_argument);
  EXPECT_THROW((void)played_reference(a, 0.0, 0.25, 0.25, 0.01, 0.1, 4000.0),
               std::invalid_argument);
}

TEST(PlayedReference, MetricsAgainstGivenAndPlayed) {
  // A finished job's recording, written by hand: the loop played level * played and measured
  // a = level * played + e with e known; the error against the given reference is then
  // level * (given - played) + e, sample by sample, computed independently here.
  const std::size_t n = 8000;
  std::vector<double> given(n);
  for (std::size_t i = 0; i < n; ++i) given[i] = std::cos(2.0 * std::numbers::pi * 3.0 * i * kDt);
  const auto played = played_reference(given, kDt, 0.1, 0.1, 0.01, 0.5, 4000.0);
  ASSERT_FALSE(played.as_given);
  rt::Job job;
  job.level_scale = 2.0;
  job.samples_executed = n;
  auto& r = job.recording;
  r.samples = n;
  for (auto* v : {&r.t, &r.aref, &r.a, &r.err, &r.x, &r.dp, &r.ysp, &r.u}) v->assign(n, 0.0);
  double se = 0.0, sg = 0.0, sd = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = 0.01 * std::sin(0.37 * static_cast<double>(i));
    r.aref[i] = 2.0 * played.a_m_s2[i];
    r.a[i] = r.aref[i] - e;
    r.err[i] = e;
    se += e * e;
    const double eg = 2.0 * given[i] - r.a[i];
    sg += eg * eg;
    const double d = 2.0 * (given[i] - played.a_m_s2[i]);
    sd += d * d;
  }
  auto m = run_metrics(job, kDt);
  add_given_reference_metrics(m, job, played, given);
  EXPECT_NEAR(m.accel_error_rms_m_s2, std::sqrt(se / n), 1e-12);
  EXPECT_NEAR(m.accel_error_rms_given_m_s2, std::sqrt(sg / n), 1e-12);
  EXPECT_NEAR(m.reference_difference_rms_m_s2, std::sqrt(sd / n), 1e-12);
  EXPECT_GT(m.accel_error_rms_given_m_s2, 2.0 * m.accel_error_rms_m_s2);  // the fades cost
  EXPECT_FALSE(m.reference_as_given);
  EXPECT_EQ(m.reference_reason, played.reason);
  // Without the references the given-reference figures are the played ones.
  const auto m0 = run_metrics(job, kDt);
  EXPECT_EQ(m0.accel_error_rms_given_m_s2, m0.accel_error_rms_m_s2);
  EXPECT_EQ(m0.reference_difference_rms_m_s2, 0.0);
}

TEST(PlayedReference, AConditionedRecordIsReportedAgainstTheRecordBeforeItsConditioning) {
  // The run played the conditioned record as it is (tolerance 1: no fade); the user's record
  // before conditioning carries a slow baseline drift the conditioning removed. Against it the
  // error is level * (given - conditioned) + e; against the conditioned record it is e, as
  // against the played one; the true figure uses a_true. Computed independently here.
  const std::size_t n = 8000;
  std::vector<double> conditioned(n), given(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * kDt;
    conditioned[i] = std::sin(2.0 * std::numbers::pi * 3.0 * t);
    given[i] = conditioned[i] + 0.2 + 0.1 * t;
  }
  const auto played = played_reference(conditioned, kDt, 0.1, 0.1, 1.0, 0.5, 4000.0);
  ASSERT_TRUE(played.as_given);
  rt::Job job;
  job.level_scale = 0.5;
  job.samples_executed = n;
  auto& r = job.recording;
  r.samples = n;
  for (auto* v : {&r.t, &r.aref, &r.a, &r.err, &r.x, &r.dp, &r.ysp, &r.u, &r.a_true})
    v->assign(n, 0.0);
  double se = 0.0, sg = 0.0, st = 0.0, sd = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = 0.01 * std::sin(0.37 * static_cast<double>(i));
    const double e_true = 0.004 * std::cos(0.11 * static_cast<double>(i));
    r.aref[i] = 0.5 * conditioned[i];
    r.a[i] = r.aref[i] - e;
    r.a_true[i] = r.aref[i] - e_true;
    r.err[i] = e;
    se += e * e;
    const double eg = 0.5 * given[i] - r.a[i];
    sg += eg * eg;
    const double et = 0.5 * given[i] - r.a_true[i];
    st += et * et;
    const double d = 0.5 * (given[i] - conditioned[i]);
    sd += d * d;
  }
  auto m = run_metrics(job, kDt);
  add_given_reference_metrics(m, job, played, conditioned, given);
  EXPECT_NEAR(m.accel_error_rms_m_s2, std::sqrt(se / n), 1e-12);
  ASSERT_TRUE(m.accel_error_rms_conditioned_m_s2.has_value());
  EXPECT_NEAR(*m.accel_error_rms_conditioned_m_s2, std::sqrt(se / n), 1e-12);
  EXPECT_NEAR(m.accel_error_rms_given_m_s2, std::sqrt(sg / n), 1e-12);
  ASSERT_TRUE(m.accel_error_rms_given_true_m_s2.has_value());
  EXPECT_NEAR(*m.accel_error_rms_given_true_m_s2, std::sqrt(st / n), 1e-12);
  EXPECT_NEAR(m.reference_difference_rms_m_s2, std::sqrt(sd / n), 1e-12);
  EXPECT_FALSE(m.reference_as_given);  // conditioned: not the user's record as given
  EXPECT_EQ(m.reference_reason.rfind("conditioned as the spec asks", 0), 0u) << m.reference_reason;
  EXPECT_NE(m.reference_reason.find(played.reason), std::string::npos);
  // A reference that is not conditioned has no conditioned figure.
  auto m1 = run_metrics(job, kDt);
  add_given_reference_metrics(m1, job, played, conditioned);
  EXPECT_FALSE(m1.accel_error_rms_conditioned_m_s2.has_value());
  EXPECT_TRUE(m1.reference_as_given);
  EXPECT_EQ(m1.accel_error_rms_given_m_s2, m1.accel_error_rms_m_s2);
}

}  // namespace
}  // namespace shakelab::jobs

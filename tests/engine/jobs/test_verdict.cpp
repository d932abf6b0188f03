// The verdict of a finished run (issue 12): only a completed run that met its criterion
// passes; every early end fails with a reason naming when and why.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/jobs/verdict.hpp"

namespace shakelab::jobs {
namespace {

constexpr double kDt = 1e-4;

rt::Job job_of(rt::JobStatus status, std::size_t n = 200000) {
  rt::Job j;
  j.status = status;
  j.setpoints.resize(n);
  return j;
}

TEST(Verdict, CompletedRunMeetingItsCriterionPasses) {
  const auto j = job_of(rt::JobStatus::kCompleted, 10);
  RunMetrics m;
  m.accel_error_rms_m_s2 = 0.1;
  const auto v = run_verdict(j, m, {0.2}, kDt);
  ASSERT_TRUE(v.passed.has_value());
  EXPECT_TRUE(*v.passed);
  EXPECT_TRUE(v.reasons.empty());
}

TEST(Verdict, CompletedRunAboveItsThresholdFailsAndSaysByHowMuch) {
  const auto j = job_of(rt::JobStatus::kCompleted, 10);
  RunMetrics m;
  m.accel_error_rms_m_s2 = 0.31;
  const auto v = run_verdict(j, m, {0.2}, kDt);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0],
            "RMS acceleration error 0.31 m/s^2 is above the acceptance threshold "
            "0.2 m/s^2");
}

TEST(Verdict, AFadedReferenceIsJudgedAgainstTheReferenceAsGivenToo) {
  // Played 0.1 off the faded reference, 0.3 off the one the user gave (issue 19): it fails.
  const auto j = job_of(rt::JobStatus::kCompleted, 10);
  RunMetrics m;
  m.accel_error_rms_m_s2 = 0.1;
  m.accel_error_rms_given_m_s2 = 0.3;
  const auto v = run_verdict(j, m, {0.2}, kDt);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0],
            "RMS acceleration error 0.3 m/s^2 against the reference as given is "
            "above the acceptance threshold 0.2 m/s^2");
  m.accel_error_rms_given_m_s2 = 0.1;  // played as given: the same figure, a pass
  EXPECT_EQ(run_verdict(j, m, {0.2}, kDt).passed, std::optional<bool>(true));
}

TEST(Verdict, AConditionedRecordIsJudgedAgainstTheRecordAsConditioned) {
  // The conditioning is the user's request (issue 15): 0.5 off the record before it is
  // reported, not judged; 0.3 off the conditioned record fails, 0.1 passes.
  const auto j = job_of(rt::JobStatus::kCompleted, 10);
  RunMetrics m;
  m.accel_error_rms_m_s2 = 0.1;
  m.accel_error_rms_given_m_s2 = 0.5;
  m.accel_error_rms_conditioned_m_s2 = 0.1;
  EXPECT_EQ(run_verdict(j, m, {0.2}, kDt).passed, std::optional<bool>(true));
  m.accel_error_rms_conditioned_m_s2 = 0.3;
  const auto v = run_verdict(j, m, {0.2}, kDt);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0],
            "RMS acceleration error 0.3 m/s^2 against the record as conditioned is "
            "above the acceptance threshold 0.2 m/s^2");
}

TEST(Verdict, CompletedRunWithoutCriterionClaimsNothing) {
  const auto v = run_verdict(job_of(rt::JobStatus::kCompleted, 10), {}, {}, kDt);
  EXPECT_FALSE(v.passed.has_value());
}

TEST(Verdict, OperatorAbortNeverPassesEvenWithATinyError) {
  // The case: aborted at 5.8 s of a 20 s reference, error well under the threshold.
  auto j = job_of(rt::JobStatus::kAborted);
  j.abort.trip.reason = rt::TripReason::kOperator;
  j.abort.at_sample = 58000;
  RunMetrics m;
  m.accel_error_rms_m_s2 = 0.01;
  const auto v = run_verdict(j, m, {0.2}, kDt);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0], "aborted at 5.8 s of 20 s by operator");
  // With no criterion at all it still fails: it did not play its reference.
  EXPECT_EQ(run_verdict(j, m, {}, kDt).passed, std::optional<bool>(false));
}

TEST(Verdict, ShutdownIsAnInterruptionNotAnOperatorAbort) {
  auto j = job_of(rt::JobStatus::kAborted);
  j.abort.trip.reason = rt::TripReason::kOperator;
  j.abort.at_sample = 12340;  // 1.234 s exactly enough: 12345 would sit on a rounding tie
  const auto v = run_verdict(j, {}, {}, kDt, EndCause::kShutdown);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  EXPECT_EQ(v.reasons.at(0), "interrupted at 1.234 s of 20 s by the server's shutdown");
}

TEST(Verdict, InterlockTripNamesReasonChannelValueAndLimit) {
  auto j = job_of(rt::JobStatus::kAborted);
  j.abort.trip = {rt::TripReason::kStroke, 0.1401, 0.14, rt::SensorChannel::kNone};
  j.abort.at_sample = 27900;
  RunMetrics m;
  m.stop = StopMetrics{};
  m.stop->above_limit = true;
  m.stop->planned_decel_m_s2 = 7.5;
  const auto v = run_verdict(j, m, {0.2}, kDt);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  ASSERT_EQ(v.reasons.size(), 2u);
  EXPECT_EQ(v.reasons[0],
            "stopped at 2.79 s of 20 s by the stroke interlock: value 0.1401, limit 0.14");
  EXPECT_NE(v.reasons[1].find("7.5 m/s^2"), std::string::npos) << v.reasons[1];

  j.abort.trip = {rt::TripReason::kSensor, 2000, 2000, rt::SensorChannel::kDisplacement};
  EXPECT_EQ(run_verdict(j, {}, {}, kDt).reasons.at(0),
            "stopped at 2.79 s of 20 s by the sensor interlock (x): value 2000, limit 2000");
}

TEST(Verdict, FailedRunsFail) {
  EXPECT_EQ(run_verdict(job_of(rt::JobStatus::kFailed, 10), {}, {0.2}, kDt).passed,
            std::optional<bool>(false));
  const auto v = failed_verdict("the archive is full");
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  EXPECT_EQ(v.reasons.at(0), "failed: the archive is full");
}

// A tracked record of `seconds`: aref a sum of sines over 1-30 Hz, a = gain x aref.
rt::Job tracked(rt::JobStatus status, double gain, double seconds = 8.0) {
  constexpr double dt = 1e-3;
  const auto n = static_cast<std::size_t>(seconds / dt);
  rt::Job j = job_of(status, n);
  j.samples_executed = n;
  j.recording.samples = n;
  j.recording.aref.resize(n);
  j.recording.a.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    double v = 0.0;
    for (double f = 1.0; f <= 30.0; f *= 1.3) v += std::sin(2.0 * M_PI * f * t + f);
    j.recording.aref[i] = v;
    j.recording.a[i] = gain * v;
  }
  return j;
}

Criteria spectra_criteria() {
  Criteria c;
  c.response_spectrum = ResponseSpectrumCriterion{};
  c.response_spectrum->band_lo_hz = 2.0;
  c.response_spectrum->band_hi_hz = 25.0;
  c.psd = PsdCriterion{};
  c.psd->band_lo_hz = 2.0;
  c.psd->band_hi_hz = 25.0;
  return c;
}

TEST(Verdict, ResponseSpectrumAndPsdFeedTheOneVerdict) {
  constexpr double dt = 1e-3;
  const auto c = spectra_criteria();
  // Tracking exactly: TRS/RRS is 1 and the PSDs agree, so the completed run passes.
  const auto ok = run_verdict(tracked(rt::JobStatus::kCompleted, 1.0), {}, c, dt);
  ASSERT_TRUE(ok.response_spectrum && ok.psd);
  EXPECT_EQ(ok.passed, std::optional<bool>(true));
  EXPECT_NEAR(ok.response_spectrum->ratio_min, 1.0, 1e-9);
  EXPECT_NEAR(ok.psd->worst_db, 0.0, 1e-9);
  // 20 % short: TRS/RRS 0.8 is below the -10 % tolerance; the PSD, -1.9 dB, is within 3 dB.
  const auto low = run_verdict(tracked(rt::JobStatus::kCompleted, 0.8), {}, c, dt);
  EXPECT_EQ(low.passed, std::optional<bool>(false));
  ASSERT_EQ(low.reasons.size(), 1u);
  EXPECT_NE(low.reasons[0].find("TRS/RRS 0.8..0.8"), std::string::npos) << low.reasons[0];
  EXPECT_TRUE(low.psd->passed);
  // Half the amplitude: -6 dB misses the PSD band as well.
  const auto half = run_verdict(tracked(rt::JobStatus::kCompleted, 0.5), {}, c, dt);
  EXPECT_EQ(half.reasons.size(), 2u);
  EXPECT_NE(half.reasons[1].find("PSD -6.02 dB"), std::string::npos) << half.reasons[1];
}

TEST(Verdict, AnAbortedRunWithPerfectSpectraStillFails) {
  auto j = tracked(rt::JobStatus::kAborted, 1.0);
  j.abort.trip.reason = rt::TripReason::kOperator;
  j.abort.at_sample = 8000;
  const auto v = run_verdict(j, {}, spectra_criteria(), 1e-3);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  ASSERT_TRUE(v.response_spectrum);
  EXPECT_TRUE(v.response_spectrum->passed);  // reported over what it tracked, never a pass
  EXPECT_EQ(v.reasons.at(0), "aborted at 8 s of 8 s by operator");
}

TEST(Verdict, ACriterionThatCannotBeEvaluatedFails) {
  Criteria c;
  c.psd = PsdCriterion{};
  c.psd->resolution_hz = 0.01;  // needs 100 s of record; this one has 0.5 s
  const auto v = run_verdict(tracked(rt::JobStatus::kCompleted, 1.0, 0.5), {}, c, 1e-3);
  EXPECT_EQ(v.passed, std::optional<bool>(false));
  EXPECT_FALSE(v.psd.has_value());
  ASSERT_TRUE(v.psd_error.has_value());
  EXPECT_NE(v.reasons.at(0).find("PSD not evaluated"), std::string::npos);
}

}  // namespace
}  // namespace shakelab::jobs

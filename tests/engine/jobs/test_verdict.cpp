// The verdict of a finished run (issue 12): only a completed run that met its criterion
// passes; every early end fails with a reason naming when and why.
#include <gtest/gtest.h>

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
  EXPECT_EQ(v.reasons[0], "RMS acceleration error 0.31 m/s^2 is above the acceptance threshold "
                          "0.2 m/s^2");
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
  EXPECT_EQ(v.reasons[0], "stopped at 2.79 s of 20 s by the stroke interlock: value 0.1401, limit 0.14");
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

}  // namespace
}  // namespace shakelab::jobs

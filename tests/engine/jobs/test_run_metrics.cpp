// Run metrics against the simulator's truth (issue 15/19): the error against the true table
// acceleration is rms(aref - a_true) over the tracking phase, apart from the sensor's noise,
// and there is none when the plant offers no truth (hardware).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/jobs/run_metrics.hpp"

namespace shakelab::jobs {
namespace {

rt::Job noisy_tracking(std::size_t n) {
  rt::Job j;
  j.status = rt::JobStatus::kCompleted;
  j.setpoints.resize(n);
  j.samples_executed = n;
  auto& r = j.recording;
  r.samples = n;
  for (auto* v : {&r.t, &r.aref, &r.a, &r.err, &r.x, &r.dp, &r.ysp, &r.u, &r.a_true})
    v->assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    r.aref[i] = std::sin(2.0 * M_PI * 3.0 * t);
    r.a_true[i] = 0.99 * r.aref[i];                   // 1 % short in truth
    r.a[i] = r.a_true[i] + ((i % 2) ? 0.05 : -0.05);  // plus a +/-0.05 sensor noise
    r.err[i] = r.aref[i] - r.a[i];
  }
  return j;
}

TEST(RunMetrics, ErrorAgainstTheTrueAccelerationLeavesTheSensorNoiseOut) {
  const auto j = noisy_tracking(10000);  // 10 s, 30 whole periods
  const auto m = run_metrics(j, 1e-3);
  ASSERT_TRUE(m.accel_error_rms_true_m_s2.has_value());
  // rms(0.01 sin) = 0.01/sqrt(2); the measured error adds the 0.05 noise in quadrature.
  EXPECT_NEAR(*m.accel_error_rms_true_m_s2, 0.01 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(m.accel_error_rms_m_s2, std::hypot(0.01 / std::sqrt(2.0), 0.05), 1e-4);

  auto hw = noisy_tracking(10000);
  hw.recording.a_true.clear();  // the loop clears it when the plant offers no truth
  EXPECT_FALSE(run_metrics(hw, 1e-3).accel_error_rms_true_m_s2.has_value());
}

}  // namespace
}  // namespace shakelab::jobs

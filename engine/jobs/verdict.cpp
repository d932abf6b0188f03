#include "engine/jobs/verdict.hpp"

#include <cstdio>

namespace shakelab::jobs {

namespace {

// %g with `digits` significant digits: "5.8", "20", "0.1401".
std::string num(double v, int digits = 4) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string why_stopped(const rt::Job& job, double dt_s, EndCause cause) {
  const double at_s = static_cast<double>(job.abort.at_sample) * dt_s;
  const double of_s = static_cast<double>(job.setpoints.size()) * dt_s;
  const std::string when = " at " + num(at_s) + " s of " + num(of_s) + " s";
  const rt::Trip& t = job.abort.trip;
  if (t.reason == rt::TripReason::kOperator) {
    return cause == EndCause::kShutdown ? "interrupted" + when + " by the server's shutdown"
                                        : "aborted" + when + " by operator";
  }
  std::string s = "stopped" + when + " by the " + rt::to_string(t.reason) + " interlock";
  if (t.channel != rt::SensorChannel::kNone) s += std::string(" (") + rt::to_string(t.channel) + ")";
  return s + ": value " + num(t.value) + ", limit " + num(t.limit);
}

}  // namespace

Verdict run_verdict(const rt::Job& job, const RunMetrics& m, const Criteria& c, double dt_s,
                    EndCause cause) {
  Verdict v;
  switch (job.status) {
    case rt::JobStatus::kCompleted:
      break;
    case rt::JobStatus::kAborted:
      v.reasons.push_back(why_stopped(job, dt_s, cause));
      if (m.stop && m.stop->above_limit)
        v.reasons.push_back("the stop had to exceed the stop acceleration limit (planned " +
                            num(m.stop->planned_decel_m_s2, 3) + " m/s^2): the stroke left no "
                            "gentler way");
      break;
    default:
      v.reasons.push_back(std::string("the run ended ") + rt::to_string(job.status) +
                          " on the loop");
  }
  if (c.accel_error_rms_m_s2 && m.accel_error_rms_m_s2 > *c.accel_error_rms_m_s2) {
    v.reasons.push_back("RMS acceleration error " + num(m.accel_error_rms_m_s2) +
                        " m/s^2 is above the acceptance threshold " +
                        num(*c.accel_error_rms_m_s2) + " m/s^2");
  }
  if (!v.reasons.empty())
    v.passed = false;
  else if (c.accel_error_rms_m_s2)
    v.passed = true;
  return v;
}

Verdict failed_verdict(const std::string& why) { return {false, {"failed: " + why}}; }

}  // namespace shakelab::jobs

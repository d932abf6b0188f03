#include "engine/jobs/verdict.hpp"

#include <algorithm>
#include <cstdio>
#include <span>
#include <stdexcept>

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
  if (t.channel != rt::SensorChannel::kNone)
    s += std::string(" (") + rt::to_string(t.channel) + ")";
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
                            num(m.stop->planned_decel_m_s2, 3) +
                            " m/s^2): the stroke left no "
                            "gentler way");
      break;
    default:
      v.reasons.push_back(std::string("the run ended ") + rt::to_string(job.status) +
                          " on the loop");
  }
  // Judged against the reference as played and as the user asked for it (issue 19: a fade the
  // server applied is no excuse), whichever is worse; they are equal for a reference played as
  // given. A conditioned record is asked for as conditioned: what the conditioning changed is
  // the user's request, reported apart (accel_error_rms_given_m_s2, reference_summary).
  const double asked = m.accel_error_rms_conditioned_m_s2.value_or(m.accel_error_rms_given_m_s2);
  const bool asked_worse = asked > m.accel_error_rms_m_s2;
  const double rms = asked_worse ? asked : m.accel_error_rms_m_s2;
  const char* against = m.accel_error_rms_conditioned_m_s2
                            ? " m/s^2 against the record as conditioned"
                            : " m/s^2 against the reference as given";
  if (c.accel_error_rms_m_s2 && rms > *c.accel_error_rms_m_s2) {
    v.reasons.push_back("RMS acceleration error " + num(rms) + (asked_worse ? against : " m/s^2") +
                        " is above the acceptance threshold " + num(*c.accel_error_rms_m_s2) +
                        " m/s^2");
  }
  // The spectra compare the measured acceleration with the reference as played, over the
  // tracking phase (the stop's samples are not the test).
  const std::size_t n = std::min(job.samples_executed, job.recording.samples);
  const std::span<const double> a(job.recording.a.data(), n), ref(job.recording.aref.data(), n);
  if (c.response_spectrum) {
    try {
      v.response_spectrum = check_response_spectrum(a, ref, dt_s, *c.response_spectrum);
      const auto& r = *v.response_spectrum;
      if (!r.passed)
        v.reasons.push_back("TRS/RRS " + num(r.ratio_min) + ".." + num(r.ratio_max) + " over " +
                            num(c.response_spectrum->band_lo_hz) + "-" +
                            num(c.response_spectrum->band_hi_hz) + " Hz is outside the band " +
                            num(1.0 + c.response_spectrum->lower_tolerance) + ".." +
                            num(1.0 + c.response_spectrum->upper_tolerance));
    } catch (const std::invalid_argument& e) {
      v.response_spectrum_error = e.what();
      v.reasons.push_back(std::string("response spectrum not evaluated: ") + e.what());
    }
  }
  if (c.psd) {
    try {
      v.psd = check_psd(a, ref, dt_s, *c.psd);
      if (!v.psd->passed)
        v.reasons.push_back("PSD " + num(v.psd->worst_db, 3) + " dB at " +
                            num(v.psd->worst_freq_hz) + " Hz is beyond +/-" +
                            num(c.psd->tolerance_db) + " dB");
    } catch (const std::invalid_argument& e) {
      v.psd_error = e.what();
      v.reasons.push_back(std::string("PSD not evaluated: ") + e.what());
    }
  }
  const bool any_criterion = c.accel_error_rms_m_s2 || c.response_spectrum || c.psd;
  if (!v.reasons.empty())
    v.passed = false;
  else if (any_criterion)
    v.passed = true;
  return v;
}

Verdict failed_verdict(const std::string& why) {
  Verdict v;
  v.passed = false;
  v.reasons = {"failed: " + why};
  return v;
}

}  // namespace shakelab::jobs

#include "engine/rt/job_runner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shakelab::rt {

const char* to_string(CyclePhase p) noexcept {
  switch (p) {
    case CyclePhase::kIdle:
      return "idle";
    case CyclePhase::kTracking:
      return "tracking";
    case CyclePhase::kAbortFade:
      return "abort_fade";
    case CyclePhase::kCentering:
      return "centering";
    case CyclePhase::kSensorNull:
      return "sensor_null";
    case CyclePhase::kDone:
      return "done";
  }
  return "unknown";
}

const char* to_string(LoopEventType t) noexcept {
  switch (t) {
    case LoopEventType::kJobStarted:
      return "job_started";
    case LoopEventType::kJobFinished:
      return "job_finished";
    case LoopEventType::kInterlockTrip:
      return "interlock_trip";
    case LoopEventType::kStartRefused:
      return "start_refused";
    case LoopEventType::kFaultCleared:
      return "fault_cleared";
    case LoopEventType::kResetRefused:
      return "reset_refused";
    case LoopEventType::kGainsApplied:
      return "gains_applied";
  }
  return "unknown";
}

namespace {

control::Setpoint scaled(const control::Setpoint& s, double w) noexcept {
  return {s.a_ref_m_s2 * w, s.d_ref_m * w, s.v_ref_m_s * w, s.dp_des_n_s * w, s.u_ff_v * w};
}

bool drive_active(const control::Setpoint& s) noexcept {
  return s.a_ref_m_s2 != 0.0 || s.dp_des_n_s != 0.0 || s.u_ff_v != 0.0 || s.d_ref_m != 0.0;
}

// 1 -> 0 over n cycles: 0.5*(1 + cos(pi*k/n)).
double taper_down(std::size_t k, std::size_t n) noexcept {
  if (k >= n) return 0.0;
  return 0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(n)));
}

std::size_t cycles_of(double seconds, double dt_s) noexcept {
  const double n = std::ceil(seconds / dt_s - 1e-9);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

}  // namespace

JobRunner::JobRunner(std::size_t max_rms_window_samples) : checker_(max_rms_window_samples) {}

bool JobRunner::begin(Job& job, double dt_s) noexcept {
  job_ = nullptr;
  phase_ = CyclePhase::kIdle;
  const bool prepared = job.controller && !job.setpoints.empty() &&
                        job.recording.t.size() >= job.setpoints.size() + 2 &&
                        job.status == JobStatus::kPending;
  if (!prepared || !checker_.arm(job.limits, dt_s)) {
    job.status = JobStatus::kFailed;
    return false;
  }
  job_ = &job;
  dt_s_ = dt_s;
  job.controller->reset();
  velocity_.set_crossover_hz(job.velocity_crossover_hz);
  velocity_.reset();
  abort_requested_ = false;
  fade_cycles_ = cycles_of(job.limits.abort_fade_s, dt_s);
  null_cycles_ = cycles_of(job.settle.sensor_null_ramp_s, dt_s);
  phase_cycles_ = rest_cycles_ = 0;
  last_u_ = 0.0;
  have_last_dpress_ = false;
  phase_ = CyclePhase::kTracking;
  return true;
}

void JobRunner::set_tvc_gains(double kd, double kv, double ka) noexcept {
  if (job_ != nullptr) job_->controller->set_tvc_gains(kd, kv, ka);
}

double JobRunner::progress() const noexcept {
  if (job_ == nullptr || job_->setpoints.empty()) return 0.0;
  return static_cast<double>(job_->samples_executed) / static_cast<double>(job_->setpoints.size());
}

double JobRunner::centering_pd(const io::Measurements& m, double v,
                               const SettleParams& s) const noexcept {
  // Eq-24-like three-term law on measured signals; a non-finite a drops its term only.
  const double a_term = std::isfinite(m.a_m_s2) ? s.ka_v_m_s2 * m.a_m_s2 : 0.0;
  const double u = -s.kp_v_m * m.x_m - s.kv_v_m_s * v - a_term;
  return std::isfinite(u) ? u : 0.0;
}

void JobRunner::enter_abort(const Trip& trip, const io::Measurements& m) noexcept {
  Job& j = *job_;
  j.abort.trip = trip;
  j.abort.t_s = m.t_s;
  j.abort.at_sample = j.samples_executed;
  phase_cycles_ = 0;
  rest_cycles_ = 0;
  if (trip.reason == TripReason::kSensor || trip.reason == TripReason::kIo) {
    // No measurement can be trusted (a failed sensor, or a failed link whose plant hands out
    // only fresh readings from now on, NaN otherwise): ramp the last sane command to null.
    null_from_v_ = last_u_;
    phase_ = CyclePhase::kSensorNull;
  } else {
    fade_index_ = j.samples_executed;
    phase_ = CyclePhase::kAbortFade;
  }
}

void JobRunner::record_and_publish(const io::Measurements& m, double aref, double u,
                                   const TelemetryOut& out) noexcept {
  // Pressure-force derivative from the measured chamber pressures, backward difference.
  const double dpress = m.p1_pa - m.p2_pa;
  const double area = job_ != nullptr ? job_->piston_area_m2 : 0.0;
  dp_n_s_ = have_last_dpress_ ? area * (dpress - last_dpress_pa_) / dt_s_ : 0.0;
  last_dpress_pa_ = dpress;
  have_last_dpress_ = std::isfinite(dpress);
  const double err = aref - m.a_m_s2;
  if (job_ != nullptr) {
    Recording& r = job_->recording;
    const std::size_t i = r.samples;
    if (i < r.t.size()) {
      r.t[i] = m.t_s;
      r.a[i] = m.a_m_s2;
      r.x[i] = m.x_m;
      r.ysp[i] = m.spool_m;
      r.u[i] = u;
      if (i < r.aref.size()) {  // runs only
        r.aref[i] = aref;
        r.err[i] = err;
        r.dp[i] = dp_n_s_;
      }
      if (i < r.p1.size()) {
        r.p1[i] = m.p1_pa;
        r.p2[i] = m.p2_pa;
        r.load_cell[i] = m.load_cell_n;
      }
      r.samples = i + 1;
    }
  }
  if (out.ring != nullptr) {
    const TelemetrySample s{
        job_ != nullptr ? job_->id : 0, m.t_s, aref, m.a_m_s2, err, m.x_m, dp_n_s_, m.spool_m, u,
        checker_.rms_error_m_s2(),      phase_};
    if (!out.ring->try_push(s) && out.dropped != nullptr) {
      out.dropped->fetch_add(1, std::memory_order_relaxed);
    }
  }
}

CycleReport JobRunner::step(io::Plant& plant, int overrun_streak,
                            const TelemetryOut& out) noexcept {
  CycleReport report;
  if (job_ == nullptr) {
    report.finished = true;
    return report;
  }
  Job& j = *job_;
  const std::size_t total = j.setpoints.size();
  const io::Measurements m = plant.read();
  v_m_s_ = velocity_.update(m.x_m, m.a_m_s2, dt_s_);

  double aref = 0.0;
  double u = 0.0;
  switch (phase_) {
    case CyclePhase::kTracking: {
      const std::size_t n = j.samples_executed;
      const control::Setpoint sp = scaled(j.setpoints[n], j.envelope(n, dt_s_));
      aref = sp.a_ref_m_s2;
      const double u_ctrl = j.controller->update(m, sp);
      Trip trip = checker_.check(m, {v_m_s_, aref, u_ctrl, drive_active(sp), true, overrun_streak});
      // A controller answering NaN is treated as a failed signal, like a NaN sensor.
      if (!trip.tripped() && !std::isfinite(u_ctrl)) {
        trip = {TripReason::kSensor, u_ctrl, 0.0, SensorChannel::kValveCmd};
      }
      if (!trip.tripped() && abort_requested_) trip = {TripReason::kOperator, 0.0, 0.0, {}};
      if (trip.tripped()) {
        enter_abort(trip, m);  // at_sample = n, the fade continues from n + 1
        ++j.samples_executed;
        report.tripped_now = true;
        if (phase_ == CyclePhase::kSensorNull) {
          u = null_from_v_;  // first step of the ramp, gain 1
          ++phase_cycles_;
        } else {
          // First cycle of the fade (gain 1): reuse this cycle's command rather than calling
          // the controller twice on one sample.
          u = j.has_tvc ? u_ctrl : u_ctrl + centering_pd(m, v_m_s_, j.settle);
          ++fade_index_;
          ++phase_cycles_;
        }
      } else {
        u = u_ctrl;
        if (++j.samples_executed == total) {
          j.status = JobStatus::kCompleted;
          phase_ = CyclePhase::kDone;
        }
      }
      break;
    }
    case CyclePhase::kAbortFade: {
      const double g = taper_down(phase_cycles_, fade_cycles_);
      const control::Setpoint sp =
          fade_index_ < total ? scaled(j.setpoints[fade_index_], j.envelope(fade_index_, dt_s_) * g)
                              : control::Setpoint{};
      aref = sp.a_ref_m_s2;
      const double u_ctrl = j.controller->update(m, sp);
      const double pd = centering_pd(m, v_m_s_, j.settle);
      u = j.has_tvc ? u_ctrl : u_ctrl + pd;
      if (!std::isfinite(u)) u = pd;
      ++fade_index_;
      if (++phase_cycles_ >= fade_cycles_) {
        phase_ = CyclePhase::kCentering;
        phase_cycles_ = 0;
      }
      break;
    }
    case CyclePhase::kCentering: {
      u = centering_pd(m, v_m_s_, j.settle);
      const bool at_rest = std::abs(m.x_m) < j.settle.rest_displacement_m &&
                           std::abs(v_m_s_) < j.settle.rest_velocity_m_s;
      rest_cycles_ = at_rest ? rest_cycles_ + 1 : 0;
      ++phase_cycles_;
      if (static_cast<double>(rest_cycles_) * dt_s_ >= j.settle.rest_hold_s - 1e-12) {
        j.abort.settled = true;
        phase_ = CyclePhase::kDone;
      } else if (static_cast<double>(phase_cycles_) * dt_s_ >= j.settle.centering_timeout_s) {
        phase_ = CyclePhase::kDone;
      }
      break;
    }
    case CyclePhase::kSensorNull: {
      // k = 1..n: the last command is ramped out, and while the accelerometer is still sane
      // its term of the centering law damps the oil column (nearly undamped at a closed
      // valve); no displacement term, since x may be the failed signal.
      const bool a_sane =
          j.abort.trip.channel != SensorChannel::kAcceleration && std::isfinite(m.a_m_s2);
      // After the ramp, a tail as long again of damping alone lets the ringing die out.
      u = null_from_v_ * taper_down(phase_cycles_, null_cycles_) -
          (a_sane ? j.settle.ka_v_m_s2 * m.a_m_s2 : 0.0);
      const std::size_t null_total = a_sane ? 2 * null_cycles_ : null_cycles_;
      if (phase_cycles_ >= null_total) u = 0.0;
      if (++phase_cycles_ > null_total) {
        // The valve is at null: the table is hydraulically locked where it is.
        j.abort.settled = true;
        phase_ = CyclePhase::kDone;
      }
      break;
    }
    case CyclePhase::kIdle:
    case CyclePhase::kDone:
      break;
  }

  const double lim = j.limits.valve_limit_v;
  u = std::isfinite(u) ? std::clamp(u, -lim, lim) : 0.0;
  plant.write(u);
  last_u_ = u;
  record_and_publish(m, aref, u, out);
  plant.advance();
  ++j.cycles_executed;

  if (phase_ == CyclePhase::kDone) {
    if (j.status != JobStatus::kCompleted) {
      j.status = JobStatus::kAborted;
      j.abort.settled_t_s = m.t_s + dt_s_;
    }
    report.finished = true;
  }
  report.phase = phase_;
  return report;
}

void JobRunner::idle_step(io::Plant& plant, const SettleParams& settle, bool hold,
                          const TelemetryOut& out) noexcept {
  const io::Measurements m = plant.read();
  dt_s_ = plant.dt_s();
  v_m_s_ = velocity_.update(m.x_m, m.a_m_s2, dt_s_);
  double u = hold ? centering_pd(m, v_m_s_, settle) : 0.0;
  const double lim = 10.0;  // the plant saturates too; a PD hold never comes near it
  u = std::clamp(u, -lim, lim);
  plant.write(u);
  phase_ = CyclePhase::kIdle;
  record_and_publish(m, 0.0, u, out);
  plant.advance();
}

}  // namespace shakelab::rt

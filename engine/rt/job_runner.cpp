#include "engine/rt/job_runner.hpp"

#include "engine/enum_tables.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "engine/rt/stop_planner.hpp"

namespace shakelab::rt {

const char* to_string(CyclePhase p) noexcept { return enum_name(p); }

const char* to_string(LoopEventType t) noexcept { return enum_name(t); }

namespace {

control::Setpoint scaled(const control::Setpoint& s, double w) noexcept {
  return {s.a_ref_m_s2 * w, s.d_ref_m * w, s.v_ref_m_s * w, s.dp_des_n_s * w, s.u_ff_v * w};
}

bool drive_active(const control::Setpoint& s) noexcept {
  return s.a_ref_m_s2 != 0.0 || s.dp_des_n_s != 0.0 || s.u_ff_v != 0.0 || s.d_ref_m != 0.0;
}

bool same_bits(double a, double b) noexcept {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// What a stop may trust after `t` (see StopMode). A failed transducer is not a reason to
// distrust the others, but the FL controller reads x, v, P1 and P2: after any sensor or
// pressure trip it is dropped and the stop runs on the valve law with what is left.
StopMode mode_for(const Trip& t, const Job& j, const io::Measurements& m) noexcept {
  if (t.reason == TripReason::kSensor) {
    switch (t.channel) {
      case SensorChannel::kDisplacement:
        return std::isfinite(m.a_m_s2) ? StopMode::kNoPosition : StopMode::kNull;
      case SensorChannel::kAcceleration:
        return std::isfinite(m.x_m) ? StopMode::kNoAcceleration : StopMode::kNull;
      default:
        return StopMode::kDriveCut;  // spool, pressures, load cell, a non-finite command
    }
  }
  if (t.reason == TripReason::kPressure) return StopMode::kDriveCut;  // maybe a transducer
  // A failed I/O link hands out only fresh readings from now on, NaN otherwise: nothing to
  // close a loop on, the last sane command goes to null.
  if (t.reason == TripReason::kIo) return StopMode::kNull;
  return j.has_reference_motion ? StopMode::kWithReference : StopMode::kDriveCut;
}

}  // namespace

JobRunner::JobRunner(std::size_t max_rms_window_samples)
    : checker_(max_rms_window_samples), velocity_(1e-4, 2.0) {}

bool JobRunner::begin(Job& job, const io::Plant& plant) noexcept {
  job_ = nullptr;
  phase_ = CyclePhase::kIdle;
  const double dt = plant.dt_s();
  truth_ = dynamic_cast<const io::SimulationTruth*>(&plant);
  // A noise-free simulation repeats readings legitimately; hardware and noisy ones never do.
  const bool frozen_applies = truth_ == nullptr || truth_->sensor_noise_enabled();
  const double fc = job.velocity_crossover_hz;
  const bool prepared = job.controller && !job.setpoints.empty() &&
                        job.recording.t.size() >= job.setpoints.size() + 2 &&
                        job.status == JobStatus::kPending && fc > 0.0 && fc * dt < 0.05;
  if (!prepared || !checker_.arm(job.limits, dt, frozen_applies)) {
    job.status = JobStatus::kFailed;
    return false;
  }
  if (truth_ == nullptr) job.recording.a_true.clear();  // keeps its capacity: no free here
  job_ = &job;
  idle_ready_ = false;
  dt_s_ = dt;
  job.controller->reset();
  velocity_ = control::ComplementaryVelocityFilter(dt, fc);  // as the controller's own was
  abort_requested_ = false;
  fade_cycles_ = cycles_of(job.limits.abort_fade_s, dt);
  null_cycles_ = cycles_of(job.stop.sensor_null_ramp_s, dt);
  phase_cycles_ = rest_cycles_ = 0;
  last_u_ = 0.0;
  spool_v_ = 0.0;
  spool_decay_ = std::exp(-dt / job.stop_model.spool_time_constant_s);
  anchor_x_ = anchor_v_ = anchor_dv_ = anchor_dx_ = last_x_ = 0.0;
  primed_ = false;
  have_last_dpress_ = false;
  phase_ = CyclePhase::kTracking;
  return true;
}

double JobRunner::progress() const noexcept {
  if (job_ == nullptr || job_->setpoints.empty()) return 0.0;
  return static_cast<double>(job_->samples_executed) / static_cast<double>(job_->setpoints.size());
}

JobRunner::Sense JobRunner::sense(const io::Measurements& m) noexcept {
  Sense s{m, {}, InterlockChecker::unusable(m)};
  // Before a trip, a failure seen now is this cycle's trip: its stop mode decides already
  // what the estimate may use. After it, the stop's mode does.
  const StopMode mode =
      phase_ == CyclePhase::kTracking || job_ == nullptr
          ? (s.failed.tripped() && job_ != nullptr ? mode_for(s.failed, *job_, s.m)
                                                   : StopMode::kWithReference)
          : job_->abort.mode;
  const bool x_ok =
      std::isfinite(m.x_m) && mode != StopMode::kNoPosition && mode != StopMode::kNull;
  const bool a_ok =
      std::isfinite(m.a_m_s2) && mode != StopMode::kNoAcceleration && mode != StopMode::kNull;
  // Without the accelerometer the chamber pressures stand in for it (rigid table, a = F/M).
  const double mass = job_ != nullptr ? job_->stop_model.moving_mass_kg : 5080.0;
  const double area = job_ != nullptr ? job_->stop_model.piston_area_m2 : 5.9e-3;
  const double dpress = m.p1_pa - m.p2_pa;
  const bool substitute = !a_ok && std::isfinite(dpress) && mode != StopMode::kNull;
  const double a = a_ok ? m.a_m_s2 : (substitute ? area * dpress / mass : 0.0);
  if (!primed_ && x_ok) {
    // A job starts the estimate at rest where the table is. Within the rest tolerance of
    // centre (every simulated job after a reset, noise included) it starts at 0, as the FL
    // controller's own filter always did, so that its figures stay what they were.
    if (job_ != nullptr && std::abs(m.x_m) > job_->stop.rest_displacement_m) {
      velocity_.reset(m.x_m);
    }
    primed_ = true;
  }
  const double v = x_ok ? velocity_.update(m.x_m, a) : velocity_.predict(a);
  // Anchor for a frozen x: reset whenever x changes, else integrate a alone from there.
  if (!same_bits(m.x_m, last_x_)) {
    anchor_x_ = m.x_m;
    anchor_v_ = v;
    anchor_dv_ = anchor_dx_ = 0.0;
  } else if (a_ok) {
    anchor_dv_ += a * dt_s_;
    anchor_dx_ += (anchor_v_ + anchor_dv_) * dt_s_;
  }
  last_x_ = m.x_m;
  s.fb = StopFeedback{x_ok ? m.x_m : velocity_.position_m(), v, a, x_ok, a_ok || substitute};
  return s;
}

double JobRunner::track(const Sense& s, int overrun_streak, CycleReport& report,
                        double& aref) noexcept {
  Job& j = *job_;
  const std::size_t n = j.samples_executed;
  const control::Setpoint sp = scaled(j.setpoints[n], j.envelope(n, dt_s_));
  aref = sp.a_ref_m_s2;
  const double u_ctrl = j.controller->update(s.m, s.fb.v_m_s, sp);
  InterlockInputs in{s.fb.v_m_s, aref, u_ctrl, drive_active(sp), true, overrun_streak};
  if (j.has_reference_motion) {
    // The braking curve of a stop as it would be planned now: the drift stopped, plus what
    // the fading reference still moves the table (see begin_stop).
    const double end =
        braking_stop_position_m(j.limits, s.m.x_m - sp.d_ref_m, s.fb.v_m_s - sp.v_ref_m_s);
    // The stroke interlock only compares this range with the stroke limit. The drive's whole
    // reach bounds the fading reference's (Job::reference_reach), so while that bound stays
    // inside the limit the exact range trips nothing either and need not be computed (it
    // takes a look-up per block of the fade, ~20); near the limit it is, as always.
    double lo = 0.0, hi = 0.0;
    j.reference_reach(lo, hi);
    in.stop_range_given = true;
    in.stop_lo_m = std::min(s.m.x_m, end + lo);
    in.stop_hi_m = std::max(s.m.x_m, end + hi);
    const double stroke = j.limits.stroke_limit_m;
    if (!(in.stop_hi_m <= stroke && in.stop_lo_m >= -stroke)) {
      j.reference_excursion(n, fade_cycles_, lo, hi);
      in.stop_lo_m = std::min(s.m.x_m, end + lo);
      in.stop_hi_m = std::max(s.m.x_m, end + hi);
    }
  }
  Trip trip = s.failed.tripped() ? s.failed : checker_.check_usable(s.m, in);
  // A controller answering NaN is treated as a failed signal, like a NaN sensor.
  if (!trip.tripped() && !std::isfinite(u_ctrl)) {
    trip = {TripReason::kSensor, u_ctrl, 0.0, SensorChannel::kValveCmd};
  }
  if (!trip.tripped() && abort_requested_) trip = {TripReason::kOperator, 0.0, 0.0, {}};
  ++j.samples_executed;
  if (!trip.tripped()) {
    if (j.samples_executed == j.setpoints.size()) {
      j.status = JobStatus::kCompleted;
      phase_ = CyclePhase::kDone;
    }
    // A held reading (an I/O link that missed this cycle's) says nothing new about the
    // table: the loop closed on it would answer a frozen plant (the pressure-rate term alone
    // stepped the command 2 V at the onset of a loss). Hold the command instead, up to
    // max_missed cycles; the controller still steps, so its state keeps time.
    return s.m.stale_cycles > 0 ? last_u_ : u_ctrl;
  }
  report.tripped_now = true;
  Sense now = s;
  begin_stop(trip, now, sp);
  if (phase_ == CyclePhase::kSensorNull) return null_valve(now);
  if (j.abort.mode == StopMode::kWithReference) {
    // The stop's first cycle (t = 0, fade gain 1) is the command already computed: the plan
    // starts from the state measured now, so its targets equal this cycle's setpoint, and
    // calling the controller twice on one sample would step its internal state twice.
    phase_cycles_ = 1;
    return u_ctrl;
  }
  aref = 0.0;  // the drive is cut
  return stop(now, aref);
}

void JobRunner::begin_stop(const Trip& trip, Sense& s, const control::Setpoint& sp) noexcept {
  Job& j = *job_;
  AbortInfo& info = j.abort;
  info.trip = trip;
  info.t_s = s.m.t_s;
  info.at_sample = j.samples_executed - 1;
  info.mode = mode_for(trip, j, s.m);
  info.actuation = info.mode == StopMode::kWithReference ? j.stop_actuation : StopActuation::kValve;
  phase_cycles_ = rest_cycles_ = 0;
  fade_index_ = info.at_sample;
  if (info.mode == StopMode::kNull) {
    null_from_v_ = null_start_command();  // nothing to close a loop on: ramp to null from it
    plan_null(s);
    phase_ = CyclePhase::kSensorNull;
    return;
  }
  if (trip.reason == TripReason::kSensor && trip.channel == SensorChannel::kDisplacement &&
      trip.limit > 0.0) {
    // Frozen x: the estimate has been pulled towards rest by the stale readings; restart it
    // from where the readings stopped changing, carried on by the accelerometer alone.
    velocity_.reset(anchor_x_ + anchor_dx_, anchor_v_ + anchor_dv_, s.fb.a_m_s2);
    s.fb.v_m_s = anchor_v_ + anchor_dv_;
    s.fb.x_m = anchor_x_ + anchor_dx_;
  }
  const double stroke = j.limits.stroke_limit_m;
  const double safe = j.end_stop_m - j.limits.stop_margin_m;
  StrokeBounds preferred{-stroke, stroke}, hard{-safe, safe};
  // The plan starts from the position and velocity, at zero acceleration: the acceleration
  // of the instant (a vibration, the oil column ringing after a drive is cut, a tracking
  // error) changes within the spool's lag, so it is the stop loop's to remove, not a state
  // for a jerk-limited plan to ramp down from.
  double x0 = s.fb.x_m, v0 = s.fb.v_m_s;
  since_trip_ = 0;
  drift_x_ = drift_v_ = 0.0;
  if (info.mode != StopMode::kWithReference && s.fb.a_trusted) {
    // A cut drive leaves the spool open for about its time constant: the table carries on
    // accelerating that long before the stop can act, so plan from one spool lag ahead.
    const double tau = j.stop_model.spool_time_constant_s;
    x0 += (v0 + 0.5 * s.fb.a_m_s2 * tau) * tau;
    v0 += s.fb.a_m_s2 * tau;
  }
  if (info.mode == StopMode::kWithReference) {
    // Plan the drift around the reference, which fades on its own, and keep room for what
    // the fading reference still moves.
    x0 -= sp.d_ref_m;
    v0 -= sp.v_ref_m_s;
    drift_x_ = x0;
    drift_v_ = v0;
    double lo = 0.0, hi = 0.0;
    j.reference_excursion(info.at_sample, fade_cycles_, lo, hi);
    preferred = {preferred.lo_m - lo, preferred.hi_m - hi};
    hard = {hard.lo_m - lo, hard.hi_m - hi};
  }
  const bool position_known = info.mode != StopMode::kNoPosition;
  plan_ = plan_stop(x0, v0, 0.0, j.limits.stop_limits(), preferred, hard, position_known);
  info.fit = plan_.fit;
  info.planned_decel_m_s2 = plan_.peak_decel_m_s2;
  info.planned_duration_s = plan_.profile.duration_s();
  double stop_s = plan_.profile.duration_s();
  if (info.mode == StopMode::kWithReference) stop_s = std::max(stop_s, j.limits.abort_fade_s);
  stop_cycles_ = cycles_of(std::min(stop_s, j.stop.max_stop_s), dt_s_);
  phase_ = CyclePhase::kStopping;
}

double JobRunner::stop_command(const Sense& s, const MotionPoint& ff,
                               const control::Setpoint& ref) noexcept {
  const Job& j = *job_;
  const MotionPoint target{ref.d_ref_m + ff.x_m, ref.v_ref_m_s + ff.v_m_s,
                           ref.a_ref_m_s2 + ff.a_m_s2, ff.j_m_s3};
  const StopGains& g = j.stop.gains;
  const double u_valve = stop_valve_command_v(g, j.stop_model, ff, target, s.fb);
  if (j.abort.mode != StopMode::kWithReference) return u_valve;
  // Through the job's own controller: its references become the whole target, so that its
  // own loops (a TVC) pull the same way as the stop's, less the drift it had at the trip,
  // released over the fade (no step in what its loops see).
  const double hold = j.fade_gain(since_trip_, fade_cycles_);
  control::Setpoint sp = ref;
  sp.d_ref_m = target.x_m - hold * drift_x_;
  sp.v_ref_m_s = target.v_m_s - hold * drift_v_;
  sp.a_ref_m_s2 = target.a_m_s2;
  if (j.abort.actuation == StopActuation::kForceRate) {
    sp.dp_des_n_s += stop_force_rate_n_s(g, j.stop_model, ff, target, s.fb);
    const double u = j.controller->update(s.m, s.fb.v_m_s, sp);
    return std::isfinite(u) ? u : u_valve;
  }
  const double u = j.controller->update(s.m, s.fb.v_m_s, sp) + u_valve;
  return std::isfinite(u) ? u : u_valve;
}

double JobRunner::stop(const Sense& s, double& aref) noexcept {
  Job& j = *job_;
  const std::size_t k = phase_cycles_;
  const MotionPoint p = plan_.profile.at(static_cast<double>(k) * dt_s_);
  control::Setpoint ref{};
  if (j.abort.mode == StopMode::kWithReference) {
    const std::size_t idx = fade_index_ + k;
    if (idx < j.setpoints.size()) {
      ref = scaled(j.setpoints[idx], j.envelope(idx, dt_s_) * j.fade_gain(k, fade_cycles_));
    }
  }
  aref = ref.a_ref_m_s2;
  const double u = stop_command(s, p, ref);
  if (++phase_cycles_ >= stop_cycles_) {
    if (j.abort.mode == StopMode::kNoPosition) {
      // Nowhere to centre to: hold the valve towards null, the table stays where it stopped.
      null_from_v_ = u;
      plan_null(s);
      phase_ = CyclePhase::kSensorNull;
      phase_cycles_ = 0;
    } else {
      start_centering(s);
    }
  }
  return u;
}

void JobRunner::start_centering(const Sense& s) noexcept {
  // From where the table is and how it still moves (a fading reference may have left it in
  // motion): come to rest, then move back to centre.
  const StopParams& p = job_->stop;
  centering_ = plan_return(s.fb.x_m, s.fb.v_m_s, 0.0, p.centering_velocity_m_s,
                           p.centering_accel_m_s2, p.centering_jerk_m_s3);
  phase_ = CyclePhase::kCentering;
  phase_cycles_ = rest_cycles_ = 0;
}

bool JobRunner::at_rest(const Sense& s) noexcept {
  // By displacement alone: |x| small and x moving less than rest_velocity over the window
  // (an accelerometer bias would leave the velocity estimate a few mm/s off rest).
  const StopParams& p = job_->stop;
  const double x = s.fb.x_m;
  if (std::abs(x) >= p.rest_displacement_m) {
    rest_cycles_ = 0;
    return false;
  }
  if (rest_cycles_ == 0) rest_x_lo_ = rest_x_hi_ = x;
  rest_x_lo_ = std::min(rest_x_lo_, x);
  rest_x_hi_ = std::max(rest_x_hi_, x);
  if (rest_x_hi_ - rest_x_lo_ > p.rest_velocity_m_s * p.rest_hold_s) {
    rest_cycles_ = 0;
    return false;
  }
  ++rest_cycles_;
  return static_cast<double>(rest_cycles_) * dt_s_ >= p.rest_hold_s - 1e-12;
}

double JobRunner::centre(const Sense& s, double& aref) noexcept {
  Job& j = *job_;
  const double t = static_cast<double>(phase_cycles_) * dt_s_;
  aref = 0.0;
  const double u = stop_command(s, centering_.at(t), control::Setpoint{});
  ++phase_cycles_;
  if (t >= centering_.duration_s() && at_rest(s)) {
    j.abort.settled = true;
    phase_ = CyclePhase::kDone;
  } else if (t >= j.stop.centering_timeout_s) {
    phase_ = CyclePhase::kDone;
  }
  return u;
}

double JobRunner::null_start_command() const noexcept {
  // The ramp starts where the spool is, so that the flow through the valve has no step: from
  // any other command the spool first runs there within a few time constants, and the table
  // with it. The last command is not that one when the loss found the controller
  // mid-transient: over 10 % datagram loss, a fresh reading after a gap stepped the one-step
  // spool inversion to -0.32 V while the spool sat near 0.03 V, and a ramp from -0.32 V shook
  // the table at 6-14 m/s^2 (planned: 1-3). The spool's own reading cannot be used: it is as
  // old as the failure.
  return spool_v_;
}

void JobRunner::plan_null(const Sense& s) noexcept {
  Job& j = *job_;
  AbortInfo& info = j.abort;
  // A cosine ramp of the command from u0 to null over T decelerates the no-load valve's
  // table (v = Kq u) at up to pi Kq |u0| / (2 T) and moves it Kq |u0| T / 2 further: as long
  // as the stop limit asks, never shorter than sensor_null_ramp_s, and never further than the
  // stroke left in the direction of motion from the last position known (none known: the
  // shortest ramp). Where the stroke allows no ramp that gentle, the run says so.
  const double kq = j.stop_model.valve_velocity_gain_m_s_v;
  const double speed = kq * std::abs(null_from_v_);
  const double a_lim = j.limits.stop_accel_limit_m_s2;
  const double t_min = j.stop.sensor_null_ramp_s;
  const double t_gentle = a_lim > 0.0 ? std::numbers::pi * speed / (2.0 * a_lim) : t_min;
  // The recording is sized (Job::max_cycles) for a stop phase of max_stop_s, then
  // centering_timeout_s + 2 sensor_null_ramp_s: a ramp after a stop phase, with its damping
  // tail as long again, must fit what centering would have had.
  const double t_cap = info.mode == StopMode::kNull
                           ? j.stop.max_stop_s
                           : std::min(j.stop.max_stop_s, t_min + 0.5 * j.stop.centering_timeout_s);
  double t_room = t_min;
  if (std::isfinite(s.fb.x_m) && speed > 0.0) {
    const double ahead =
        std::signbit(null_from_v_) ? s.fb.x_m + j.end_stop_m : j.end_stop_m - s.fb.x_m;
    const double room = std::max(0.0, ahead - j.limits.stop_margin_m);
    t_room = std::clamp(2.0 * room / speed, t_min, std::max(t_min, t_cap));
  }
  const double t = std::clamp(t_gentle, t_min, t_room);
  null_cycles_ = cycles_of(t, dt_s_);
  if (info.mode != StopMode::kNull) return;  // the ramp follows a planned stop: its figures stand
  info.planned_duration_s = t;
  info.planned_decel_m_s2 = std::numbers::pi * speed / (2.0 * t);
  info.fit = t_gentle > t_room && info.planned_decel_m_s2 > a_lim ? StopFit::kAboveLimit
                                                                  : StopFit::kPreferred;
}

double JobRunner::null_valve(const Sense& s) noexcept {
  Job& j = *job_;
  const std::size_t k = phase_cycles_;
  // The command is ramped out while the acceleration (or its pressure substitute), if any
  // is left, damps the oil column; then a tail as long again of damping alone, then 0 V.
  const bool damp = s.fb.a_trusted && j.abort.mode != StopMode::kNull;
  double u = null_from_v_ * taper_down(k, null_cycles_) -
             (damp ? j.stop.gains.valve_ka_v_m_s2 * s.fb.a_m_s2 : 0.0);
  const std::size_t total = damp ? 2 * null_cycles_ : null_cycles_;
  if (k >= total) u = 0.0;
  if (++phase_cycles_ > total) {
    j.abort.settled = true;  // the valve is at null: the table is hydraulically locked
    phase_ = CyclePhase::kDone;
  }
  return u;
}

void JobRunner::record_and_publish(const Sense& s, double aref, double u,
                                   const TelemetryOut& out) noexcept {
  const io::Measurements& m = s.m;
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
      if (i < r.a_true.size()) r.a_true[i] = truth_->true_table_accel_m_s2();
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
    const TelemetrySample t{
        job_ != nullptr ? job_->id : 0, m.t_s, aref, m.a_m_s2, err, m.x_m, dp_n_s_, m.spool_m, u,
        checker_.rms_error_m_s2(),      phase_};
    if (!out.ring->try_push(t) && out.dropped != nullptr) {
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
  const io::Measurements m = plant.read();
  const Sense s = sense(m);
  if (phase_ != CyclePhase::kTracking) ++since_trip_;
  double aref = 0.0;
  double u = 0.0;
  switch (phase_) {
    case CyclePhase::kTracking:
      u = track(s, overrun_streak, report, aref);
      break;
    case CyclePhase::kStopping:
      u = stop(s, aref);
      break;
    case CyclePhase::kCentering:
      u = centre(s, aref);
      break;
    case CyclePhase::kSensorNull:
      u = null_valve(s);
      break;
    case CyclePhase::kIdle:
    case CyclePhase::kDone:
      break;
  }
  const double lim = j.limits.valve_limit_v;
  u = std::isfinite(u) ? std::clamp(u, -lim, lim) : 0.0;
  plant.write(u);
  last_u_ = u;
  spool_v_ = spool_decay_ * spool_v_ + (1.0 - spool_decay_) * u;
  record_and_publish(s, aref, u, out);
  plant.advance();
  ++j.cycles_executed;

  if (phase_ == CyclePhase::kDone) {
    if (j.status != JobStatus::kCompleted) {
      j.status = JobStatus::kAborted;
      j.abort.settled_t_s = s.m.t_s + dt_s_;
    }
    report.finished = true;
  }
  report.phase = phase_;
  return report;
}

void JobRunner::idle_step(io::Plant& plant, const IdleHold& idle, bool hold,
                          const TelemetryOut& out) noexcept {
  if (!idle_ready_) {
    // First idle cycle after a job: the estimate restarts at the table's present position.
    idle_ready_ = true;
    phase_ = CyclePhase::kIdle;
    dt_s_ = plant.dt_s();
    const double fc = idle.velocity_crossover_hz;
    if (fc > 0.0 && fc * dt_s_ < 0.05) velocity_ = control::ComplementaryVelocityFilter(dt_s_, fc);
    const io::Measurements m0 = plant.read();
    velocity_.reset(std::isfinite(m0.x_m) ? m0.x_m : 0.0);
    have_last_dpress_ = false;
  }
  const io::Measurements m = plant.read();
  const bool x_ok = std::isfinite(m.x_m), a_ok = std::isfinite(m.a_m_s2);
  const double a = a_ok ? m.a_m_s2 : 0.0;
  const double v = x_ok ? velocity_.update(m.x_m, a) : velocity_.predict(a);
  double u = 0.0;
  if (hold && x_ok) {
    u = stop_valve_command_v(idle.gains, idle.model, MotionPoint{}, MotionPoint{},
                             StopFeedback{m.x_m, v, a, true, a_ok});
  }
  u = std::clamp(u, -idle.valve_limit_v, idle.valve_limit_v);
  plant.write(u);
  record_and_publish(Sense{m, {}, {}}, 0.0, u, out);
  plant.advance();
}

}  // namespace shakelab::rt

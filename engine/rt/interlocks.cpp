#include "engine/rt/interlocks.hpp"

#include "engine/enum_tables.hpp"

#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shakelab::rt {

const char* to_string(TripReason r) noexcept { return enum_name(r); }

const char* to_string(SensorChannel c) noexcept { return enum_name(c); }

void InterlockLimits::validate(double end_stop_m, double dt_s) const {
  auto bad = [](const char* what, double v, const char* rule) {
    std::ostringstream os;
    os << "interlocks: " << what << " = " << v << " " << rule;
    throw std::invalid_argument(os.str());
  };
  auto positive = [&](const char* what, double v) {
    if (!std::isfinite(v) || v <= 0.0) bad(what, v, "must be finite and > 0");
  };
  positive("dt_s", dt_s);
  positive("stroke_limit_m", stroke_limit_m);
  if (!(stroke_limit_m < end_stop_m)) {
    std::ostringstream os;
    os << "interlocks: stroke_limit_m = " << stroke_limit_m
       << " must lie inside the end stops at +/-" << end_stop_m << " m";
    throw std::invalid_argument(os.str());
  }
  positive("velocity_limit_m_s", velocity_limit_m_s);
  positive("valve_limit_v", valve_limit_v);
  positive("saturation_time_s", saturation_time_s);
  positive("abort_fade_s", abort_fade_s);
  positive("stop_accel_limit_m_s2", stop_accel_limit_m_s2);
  positive("stop_jerk_m_s3", stop_jerk_m_s3);
  if (!std::isfinite(stop_accel_min_m_s2) || stop_accel_min_m_s2 < 0.0 ||
      stop_accel_min_m_s2 > stop_accel_limit_m_s2) {
    bad("stop_accel_min_m_s2", stop_accel_min_m_s2, "must lie in [0, stop_accel_limit_m_s2]");
  }
  if (!std::isfinite(stop_accel_max_m_s2) || stop_accel_max_m_s2 < stop_accel_limit_m_s2) {
    bad("stop_accel_max_m_s2", stop_accel_max_m_s2, "must be finite and >= stop_accel_limit_m_s2");
  }
  if (!std::isfinite(stop_jerk_max_m_s3) || stop_jerk_max_m_s3 < stop_jerk_m_s3) {
    bad("stop_jerk_max_m_s3", stop_jerk_max_m_s3, "must be finite and >= stop_jerk_m_s3");
  }
  if (!std::isfinite(stop_margin_m) || stop_margin_m < 0.0 ||
      !(stroke_limit_m < end_stop_m - stop_margin_m)) {
    std::ostringstream os;
    os << "interlocks: stop_margin_m = " << stop_margin_m
       << " must be >= 0 and leave the end stops minus it (" << end_stop_m - stop_margin_m
       << " m) beyond stroke_limit_m = " << stroke_limit_m;
    throw std::invalid_argument(os.str());
  }
  if (!std::isfinite(pressure_min_pa) || !std::isfinite(pressure_max_pa) ||
      !(pressure_min_pa < pressure_max_pa)) {
    std::ostringstream os;
    os << "interlocks: pressure_min_pa = " << pressure_min_pa
       << " must be below pressure_max_pa = " << pressure_max_pa << ", both finite";
    throw std::invalid_argument(os.str());
  }
  if (!std::isfinite(rms_abort_m_s2) || rms_abort_m_s2 < 0.0) {
    bad("rms_abort_m_s2", rms_abort_m_s2, "must be finite and >= 0 (0 disables)");
  }
  if (rms_abort_m_s2 > 0.0) {
    positive("rms_window_s", rms_window_s);
    if (rms_window_s < dt_s) bad("rms_window_s", rms_window_s, "must cover at least one step");
  }
  if (frozen_cycles < 0 || frozen_cycles == 1) {
    bad("frozen_cycles", frozen_cycles, "must be 0 (disabled) or >= 2");
  }
  if (deadline_miss_cycles < 0) {
    bad("deadline_miss_cycles", deadline_miss_cycles, "must be >= 0 (0 disables)");
  }
}

double braking_stop_position_m(const InterlockLimits& l, double x_m, double v_m_s) noexcept {
  return x_m + std::copysign(
                   stop_distance_m(v_m_s, 0.5 * l.stop_accel_limit_m_s2, l.stop_jerk_m_s3), v_m_s);
}

InterlockChecker::InterlockChecker(std::size_t max_window_samples)
    : window_(std::make_unique<double[]>(max_window_samples > 0 ? max_window_samples : 1)),
      capacity_(max_window_samples > 0 ? max_window_samples : 1) {}

bool InterlockChecker::arm(const InterlockLimits& limits, double dt_s,
                           bool frozen_applies) noexcept {
  limits_ = limits;
  frozen_applies_ = frozen_applies && limits.frozen_cycles > 0;
  dt_s_ = dt_s;
  const double n = limits.rms_abort_m_s2 > 0.0 ? std::round(limits.rms_window_s / dt_s) : 1.0;
  const bool fits = n >= 1.0 && n <= static_cast<double>(capacity_);
  window_len_ = fits ? static_cast<std::size_t>(n) : 1;
  for (std::size_t i = 0; i < window_len_; ++i) window_[i] = 0.0;
  window_pos_ = 0;
  window_sum_ = 0.0;
  saturation_cycles_ = 0;
  // "Longer than saturation_time_s": the trip comes on the first cycle beyond it.
  saturation_limit_cycles_ = static_cast<long>(std::floor(limits.saturation_time_s / dt_s + 1e-9));
  frozen_x_ = frozen_a_ = 0;
  have_last_ = false;
  was_active_ = false;
  return fits;
}

double InterlockChecker::rms_error_m_s2() const noexcept {
  const double mean_sq = window_sum_ / static_cast<double>(window_len_);
  return mean_sq > 0.0 ? std::sqrt(mean_sq) : 0.0;
}

Trip InterlockChecker::first_non_finite(const io::Measurements& m) noexcept {
  const struct {
    double v;
    SensorChannel c;
  } channels[] = {{m.x_m, SensorChannel::kDisplacement},
                  {m.a_m_s2, SensorChannel::kAcceleration},
                  {m.spool_m, SensorChannel::kSpool},
                  {m.p1_pa, SensorChannel::kP1},
                  {m.p2_pa, SensorChannel::kP2},
                  {m.ps_pa, SensorChannel::kPs},
                  {m.pr_pa, SensorChannel::kPr},
                  {m.load_cell_n, SensorChannel::kLoadCell},
                  {m.valve_cmd_v, SensorChannel::kValveCmd}};
  for (const auto& ch : channels) {
    if (!std::isfinite(ch.v)) return {TripReason::kSensor, ch.v, 0.0, ch.c};
  }
  return {};
}

Trip InterlockChecker::first_unusable(const io::Measurements& m) noexcept {
  if (m.io_fault) {
    return {TripReason::kIo, static_cast<double>(m.stale_cycles), 0.0, SensorChannel::kNone};
  }
  return first_non_finite(m);
}

Trip InterlockChecker::check_usable(const io::Measurements& m, const InterlockInputs& in) noexcept {
  // 0. The I/O link: when it has failed, the readings are not of this cycle at all.
  // 1. Sensor sanity: a non-finite reading invalidates every check below (check() and the
  //    cycle test both, through unusable(), before they come here).

  // 2. Stroke, velocity, pressures: instantaneous limits. The stroke is checked where the
  // table is and where it would come to rest if stopped now at half the stop's acceleration
  // limit (a braking curve): the stop that follows a trip on it fits inside the stroke limit
  // with the other half of the limit to spare for what the tracking gets wrong.
  if (std::abs(m.x_m) > limits_.stroke_limit_m) {
    return {TripReason::kStroke, m.x_m, limits_.stroke_limit_m, SensorChannel::kDisplacement};
  }
  double lo = 0.0, hi = 0.0;
  if (in.stop_range_given) {
    lo = in.stop_lo_m;
    hi = in.stop_hi_m;
  } else {
    lo = hi = braking_stop_position_m(limits_, m.x_m, in.velocity_m_s);
  }
  if (hi > limits_.stroke_limit_m) {
    return {TripReason::kStroke, hi, limits_.stroke_limit_m, SensorChannel::kDisplacement};
  }
  if (lo < -limits_.stroke_limit_m) {
    return {TripReason::kStroke, lo, limits_.stroke_limit_m, SensorChannel::kDisplacement};
  }
  if (!std::isfinite(in.velocity_m_s) || std::abs(in.velocity_m_s) > limits_.velocity_limit_m_s) {
    return {TripReason::kVelocity, in.velocity_m_s, limits_.velocity_limit_m_s,
            SensorChannel::kNone};
  }
  for (const auto& [p, c] :
       {std::pair{m.p1_pa, SensorChannel::kP1}, std::pair{m.p2_pa, SensorChannel::kP2}}) {
    if (p > limits_.pressure_max_pa) return {TripReason::kPressure, p, limits_.pressure_max_pa, c};
    if (p < limits_.pressure_min_pa) return {TripReason::kPressure, p, limits_.pressure_min_pa, c};
  }

  // 3. Saturation: consecutive cycles with the command at (or beyond) the valve's limit.
  if (std::abs(in.u_v) >= limits_.valve_limit_v) {
    if (++saturation_cycles_ > saturation_limit_cycles_) {
      return {TripReason::kSaturation, static_cast<double>(saturation_cycles_) * dt_s_,
              limits_.saturation_time_s, SensorChannel::kValveCmd};
    }
  } else {
    saturation_cycles_ = 0;
  }

  // 4. Sliding-window RMS of the acceleration error, while the job is tracking.
  if (limits_.rms_abort_m_s2 > 0.0 && in.tracking) {
    const double e = in.a_ref_m_s2 - m.a_m_s2;
    const double e2 = e * e;
    window_sum_ += e2 - window_[window_pos_];
    window_[window_pos_] = e2;
    if (++window_pos_ == window_len_) {
      // Re-sum once per window so that add/subtract rounding cannot accumulate.
      window_pos_ = 0;
      double s = 0.0;
      for (std::size_t i = 0; i < window_len_; ++i) s += window_[i];
      window_sum_ = s;
    }
    const double rms = rms_error_m_s2();
    if (rms > limits_.rms_abort_m_s2) {
      return {TripReason::kRmsError, rms, limits_.rms_abort_m_s2, SensorChannel::kAcceleration};
    }
  }

  // 5. Frozen sensors: bit-identical readings while the drive asks for motion.
  if (frozen_applies_ && in.drive_active && was_active_ && have_last_) {
    frozen_x_ = std::bit_cast<std::uint64_t>(m.x_m) == std::bit_cast<std::uint64_t>(last_x_)
                    ? frozen_x_ + 1
                    : 0;
    frozen_a_ = std::bit_cast<std::uint64_t>(m.a_m_s2) == std::bit_cast<std::uint64_t>(last_a_)
                    ? frozen_a_ + 1
                    : 0;
  } else {
    frozen_x_ = frozen_a_ = 0;
  }
  last_x_ = m.x_m;
  last_a_ = m.a_m_s2;
  have_last_ = true;
  was_active_ = in.drive_active;
  if (frozen_applies_) {
    // frozen_x_ counts repeats; frozen_cycles identical readings = frozen_cycles - 1 repeats.
    if (frozen_x_ + 1 >= limits_.frozen_cycles) {
      return {TripReason::kSensor, static_cast<double>(frozen_x_ + 1),
              static_cast<double>(limits_.frozen_cycles), SensorChannel::kDisplacement};
    }
    if (frozen_a_ + 1 >= limits_.frozen_cycles) {
      return {TripReason::kSensor, static_cast<double>(frozen_a_ + 1),
              static_cast<double>(limits_.frozen_cycles), SensorChannel::kAcceleration};
    }
  }

  // 6. The loop's own deadline.
  if (limits_.deadline_miss_cycles > 0 && in.overrun_streak > limits_.deadline_miss_cycles) {
    return {TripReason::kDeadline, static_cast<double>(in.overrun_streak),
            static_cast<double>(limits_.deadline_miss_cycles), SensorChannel::kNone};
  }
  return {};
}

}  // namespace shakelab::rt

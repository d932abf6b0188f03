#pragma once
/// @file Safety interlocks checked every cycle of the loop (issue 6): stroke, velocity,
/// chamber pressures, valve saturation, sliding-window RMS acceleration error, sensor sanity
/// (non-finite or frozen signals), loss of the loop's own deadline and of the plant's I/O
/// link; and the limits of the planned stop that follows a trip (issue 12). SI units.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "engine/io/measurements.hpp"
#include "engine/rt/stop_planner.hpp"

namespace shakelab::rt {

/// Why a job was stopped before its end. kOperator is an abort command (API or stop()).
enum class TripReason : std::uint8_t {
  kNone,
  kStroke,      ///< |x|, or where a stop at half the stop limit would end, beyond stroke_limit_m
  kVelocity,    ///< |estimated velocity| beyond velocity_limit_m_s
  kPressure,    ///< P1 or P2 outside [pressure_min_pa, pressure_max_pa]
  kSaturation,  ///< |u| at the valve limit longer than saturation_time_s
  kRmsError,    ///< sliding-window RMS of a_ref - a above rms_abort_m_s2
  kSensor,      ///< a non-finite measurement, or x or a bit-identical for frozen_cycles
  kDeadline,    ///< more than deadline_miss_cycles consecutive overruns (realtime pacing)
  kOperator,    ///< abort command
  kIo,          ///< the plant's I/O path failed (Measurements::io_fault): no reading to trust
};

/// Stable lower-case name ("stroke", "rms_error", ...) for archives and events.
[[nodiscard]] const char* to_string(TripReason r) noexcept;

/// The measurement a kSensor trip refers to.
enum class SensorChannel : std::uint8_t {
  kNone,
  kDisplacement,
  kAcceleration,
  kSpool,
  kP1,
  kP2,
  kPs,
  kPr,
  kLoadCell,
  kValveCmd
};
[[nodiscard]] const char* to_string(SensorChannel c) noexcept;

/// Limits of one job (config "interlocks"). A limit <= 0 for rms_abort_m_s2, frozen_cycles or
/// deadline_miss_cycles disables that check. The frozen check never applies on a noise-free
/// simulation (the loop asks the plant, io::SimulationTruth): a noise-free table legitimately
/// repeats its readings bit for bit. On a noisy simulation or hardware it needs frozen_cycles
/// identical readings in a row: an ADC whose input carries even 0.1 LSB rms of noise repeats a
/// code with probability < 0.95 per sample, so 2000 repeats happen with p < 1e-44 (the paper's
/// 2.8 mV on a 16-bit +/-10 V converter is 9 LSB: p ~ 0.03 per sample).
struct InterlockLimits {
  double stroke_limit_m = 0.14;  ///< must lie inside the +/- v0/Aw end stops
  double velocity_limit_m_s = 1.2;
  double pressure_min_pa = -1e5;  ///< chamber pressures P1, P2
  double pressure_max_pa = 3.0e7;
  double valve_limit_v = 10.0;      ///< servovalve input saturation (plant's limit)
  double saturation_time_s = 0.05;  ///< |u| >= valve_limit_v longer than this trips
  double rms_window_s = 0.5;        ///< sliding window of the RMS error check
  double rms_abort_m_s2 = 0.0;      ///< the spec's abort threshold; 0 disables
  int frozen_cycles = 2000;         ///< 0 disables the frozen-sensor check
  int deadline_miss_cycles = 100;   ///< consecutive overruns that trip; 0 disables
  double abort_fade_s = 0.5;        ///< cosine taper of the drive after a trip or abort
  // The planned stop (rt::plan_stop): gentlest deceleration inside the stroke.
  double stop_accel_limit_m_s2 = 5.0;  ///< never exceeded when the remaining stroke allows it
  double stop_accel_min_m_s2 = 1.0;    ///< no stop is planned gentler (nor longer) than this
  double stop_accel_max_m_s2 = 30.0;   ///< hydraulic ceiling when the stroke leaves no choice
  double stop_jerk_m_s3 = 500.0;       ///< peak jerk of a stop's ramps whenever possible
  double stop_jerk_max_m_s3 = 1.0e4;   ///< hydraulic ceiling of the jerk
  /// A stop's hard bound is the end stops minus this (the simulator's cushion begins 5 mm
  /// before them); its preferred bound is stroke_limit_m.
  double stop_margin_m = 0.006;

  /// What the planner plans with: at most kStopPlanShare of the limit whenever the stroke
  /// allows it, the rest left for what the tracking gets wrong (the oil column's ringing, a
  /// specimen's reaction), so that the acceleration the table feels stays inside the limit.
  static constexpr double kStopPlanShare = 0.85;
  [[nodiscard]] StopLimits stop_limits() const noexcept {
    const double ceiling = kStopPlanShare * stop_accel_limit_m_s2;
    return {std::min(stop_accel_min_m_s2, ceiling), ceiling, stop_accel_max_m_s2, stop_jerk_m_s3,
            stop_jerk_max_m_s3};
  }
  /// Throws std::invalid_argument naming the offending values: non-finite or non-positive
  /// limits, a stroke limit not strictly inside `end_stop_m` minus stop_margin_m,
  /// pressure_min >= pressure_max, a window shorter than one step, or stop limits out of order
  /// (min <= limit <= max, jerk <= jerk_max).
  void validate(double end_stop_m, double dt_s) const;
};

/// A trip: reason and the numbers that caused it (value against limit; for frozen sensors the
/// count of identical cycles against frozen_cycles; for the stroke, the position the table
/// would stop at, which is x itself at rest).
struct Trip {
  TripReason reason = TripReason::kNone;
  double value = 0.0;
  double limit = 0.0;
  SensorChannel channel = SensorChannel::kNone;
  [[nodiscard]] bool tripped() const noexcept { return reason != TripReason::kNone; }
};

/// What the checker looks at in one cycle besides the raw measurements.
struct InterlockInputs {
  double velocity_m_s = 0.0;  ///< the cycle's velocity estimate
  double a_ref_m_s2 = 0.0;    ///< reference the controller was given this cycle
  double u_v = 0.0;           ///< command about to be written (before plant saturation)
  bool drive_active = false;  ///< the setpoint is non-zero (frozen check only then)
  bool tracking = false;      ///< job in its tracking phase (RMS error check only then)
  int overrun_streak = 0;     ///< consecutive overruns so far (0 in fast pacing)
  /// Where the table would range if stopped now at half the stop limit, when the caller
  /// knows better than x and the velocity alone (a job whose reference keeps moving the
  /// table while it fades: the drift's stop plus the faded reference's reach).
  bool stop_range_given = false;
  double stop_lo_m = 0.0;
  double stop_hi_m = 0.0;
};

/// Where the table at x moving at v would come to rest if stopped at half the stop limit
/// (stop_distance_m at 0.5 stop_accel_limit_m_s2 and stop_jerk_m_s3): the braking curve of
/// the stroke interlock. RT-safe.
[[nodiscard]] double braking_stop_position_m(const struct InterlockLimits& l, double x_m,
                                             double v_m_s) noexcept;

/// Every-cycle checker. Configure (allocates the RMS window) off the loop; arm() per job and
/// check() per cycle are RT-safe. Single thread.
class InterlockChecker {
 public:
  /// Preallocates an RMS window of up to `max_window_samples` samples.
  explicit InterlockChecker(std::size_t max_window_samples = 100000);

  /// Loads a job's limits and clears all histories; `frozen_applies` false turns the frozen
  /// check off (noise-free simulation). False (checker disarmed) when the RMS window does not
  /// fit the preallocated buffer. RT-safe.
  bool arm(const InterlockLimits& limits, double dt_s, bool frozen_applies = true) noexcept;
  /// The first non-finite measurement as a kSensor trip, or kNone. RT-safe.
  [[nodiscard]] static Trip non_finite(const io::Measurements& m) noexcept {
    return all_finite(m) ? Trip{} : first_non_finite(m);
  }
  /// A reading that cannot be used at all: the I/O link failed (kIo, before anything else:
  /// a failed link hands out NaN readings, which are the link's fault, not a sensor's), else
  /// non_finite(). RT-safe.
  [[nodiscard]] static Trip unusable(const io::Measurements& m) noexcept {
    return !m.io_fault && all_finite(m) ? Trip{} : first_unusable(m);
  }
  /// Checks in a fixed order (sensor sanity first, since every other check reads sensors)
  /// and returns the first failure, or kNone. RT-safe.
  [[nodiscard]] Trip check(const io::Measurements& m, const InterlockInputs& in) noexcept {
    const Trip t = unusable(m);
    return t.tripped() ? t : check_usable(m, in);
  }
  /// check() of a reading unusable() has passed already (the cycle tested it first): the
  /// same trips, without testing the reading twice. RT-safe.
  [[nodiscard]] Trip check_usable(const io::Measurements& m, const InterlockInputs& in) noexcept;
  /// Current sliding-window RMS of a_ref - a (m/s^2); the window's sum of squares divided by
  /// the full window length, so it reads low (never falsely high) while the window fills.
  [[nodiscard]] double rms_error_m_s2() const noexcept;
  [[nodiscard]] std::size_t max_window_samples() const noexcept { return capacity_; }

 private:
  // x - x is +0 for every finite x and NaN for an infinity or a NaN, so one sum says whether
  // every channel is finite; the ordered scans below name the one that is not.
  static bool all_finite(const io::Measurements& m) noexcept {
    const double z = ((m.x_m - m.x_m) + (m.a_m_s2 - m.a_m_s2)) +
                     ((m.spool_m - m.spool_m) + (m.p1_pa - m.p1_pa)) +
                     ((m.p2_pa - m.p2_pa) + (m.ps_pa - m.ps_pa)) +
                     ((m.pr_pa - m.pr_pa) + (m.load_cell_n - m.load_cell_n)) +
                     (m.valve_cmd_v - m.valve_cmd_v);
    return z == 0.0;
  }
  static Trip first_non_finite(const io::Measurements& m) noexcept;
  static Trip first_unusable(const io::Measurements& m) noexcept;

  InterlockLimits limits_{};
  double dt_s_ = 1e-4;
  std::unique_ptr<double[]> window_;
  std::size_t capacity_ = 0;
  std::size_t window_len_ = 1;
  std::size_t window_pos_ = 0;
  double window_sum_ = 0.0;
  long saturation_cycles_ = 0;
  long saturation_limit_cycles_ = 0;
  long frozen_x_ = 0;
  long frozen_a_ = 0;
  double last_x_ = 0.0;
  double last_a_ = 0.0;
  bool have_last_ = false;
  bool was_active_ = false;
  bool frozen_applies_ = true;
};

}  // namespace shakelab::rt

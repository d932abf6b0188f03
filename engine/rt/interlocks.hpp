#pragma once
/// @file Safety interlocks checked every cycle of the loop (issue 6): stroke, velocity,
/// chamber pressures, valve saturation, sliding-window RMS acceleration error, sensor sanity
/// (non-finite or frozen signals), loss of the loop's own deadline and of the plant's I/O
/// link. SI units.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "engine/io/measurements.hpp"

namespace shakelab::rt {

/// Why a job was stopped before its end. kOperator is an abort command (API or stop()).
enum class TripReason : std::uint8_t {
  kNone,
  kStroke,      ///< |x| beyond stroke_limit_m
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
/// deadline_miss_cycles disables that check (noise-free simulations disable frozen_cycles:
/// a noise-free table at rest legitimately repeats its readings).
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

  /// Throws std::invalid_argument naming the offending values: non-finite or non-positive
  /// limits, a stroke limit not strictly inside `end_stop_m`, pressure_min >= pressure_max,
  /// or a window shorter than one step.
  void validate(double end_stop_m, double dt_s) const;
};

/// A trip: reason and the numbers that caused it (value against limit; for frozen sensors the
/// count of identical cycles against frozen_cycles).
struct Trip {
  TripReason reason = TripReason::kNone;
  double value = 0.0;
  double limit = 0.0;
  SensorChannel channel = SensorChannel::kNone;
  [[nodiscard]] bool tripped() const noexcept { return reason != TripReason::kNone; }
};

/// What the checker looks at in one cycle besides the raw measurements.
struct InterlockInputs {
  double velocity_m_s = 0.0;  ///< estimated table velocity (rt::VelocityEstimator)
  double a_ref_m_s2 = 0.0;    ///< reference the controller was given this cycle
  double u_v = 0.0;           ///< command about to be written (before plant saturation)
  bool drive_active = false;  ///< the setpoint is non-zero (frozen check only then)
  bool tracking = false;      ///< job in its tracking phase (RMS error check only then)
  int overrun_streak = 0;     ///< consecutive overruns so far (0 in fast pacing)
};

/// Every-cycle checker. Configure (allocates the RMS window) off the loop; arm() per job and
/// check() per cycle are RT-safe. Single thread.
class InterlockChecker {
 public:
  /// Preallocates an RMS window of up to `max_window_samples` samples.
  explicit InterlockChecker(std::size_t max_window_samples = 100000);

  /// Loads a job's limits and clears all histories. False (checker disarmed) when the RMS
  /// window does not fit the preallocated buffer. RT-safe.
  bool arm(const InterlockLimits& limits, double dt_s) noexcept;
  /// Checks in a fixed order (sensor sanity first, since every other check reads sensors)
  /// and returns the first failure, or kNone. RT-safe.
  [[nodiscard]] Trip check(const io::Measurements& m, const InterlockInputs& in) noexcept;
  /// Current sliding-window RMS of a_ref - a (m/s^2); the window's sum of squares divided by
  /// the full window length, so it reads low (never falsely high) while the window fills.
  [[nodiscard]] double rms_error_m_s2() const noexcept;
  [[nodiscard]] std::size_t max_window_samples() const noexcept { return capacity_; }

 private:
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
};

}  // namespace shakelab::rt

#pragma once
/// @file Conditioning of recorded ground motions for a shake table of limited stroke and
/// velocity: baseline correction, a zero-phase high-pass, a rest-to-rest taper (displacement,
/// velocity and acceleration all start and end at zero), and the automatic choice of the
/// lowest high-pass corner that fits the table. Off-line code (allocates, plans FFTs).
///
/// The pipeline, in this order (condition_record):
///  1. baseline: the polynomial of the chosen order subtracted from the acceleration is the one
///     whose double integral best fits (least squares) the record's displacement, so the
///     correction removes displacement drift rather than acceleration offsets alone;
///  2. high-pass: the magnitude of an order-n Butterworth high-pass squared, applied as a real
///     gain on the spectrum of the zero-padded record: exactly what forward-backward
///     (filtfilt) filtering gives away from the ends, with no phase shift and no wrap;
///  3. rest-to-rest taper (rest_to_rest_taper): the displacement is faded, not the
///     acceleration, and the acceleration re-derived from it.
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace shakelab::signal {

enum class Baseline { kNone, kLinear, kQuadratic };

/// Velocity and displacement of an acceleration from rest, exact for an acceleration linear
/// between samples (trapezoid for v; d gains v*dt + (2 a0 + a1) dt^2 / 6 per step).
struct RestIntegral {
  std::vector<double> velocity;
  std::vector<double> displacement;
};
[[nodiscard]] RestIntegral integrate_from_rest(std::span<const double> accel, double dt_s);

/// Step 1 above. kNone returns the record unchanged. Throws std::invalid_argument for dt <= 0.
[[nodiscard]] std::vector<double> remove_baseline(std::span<const double> accel, double dt_s,
                                                  Baseline baseline);

/// An acceleration with a velocity and displacement consistent with it (v' = a, d' = v), not
/// necessarily starting from rest.
struct Motion {
  std::vector<double> accel;
  std::vector<double> velocity;
  std::vector<double> displacement;
};

/// Step 2 above: zero-phase high-pass with |H(f)|^2 = r^2n / (1 + r^2n), r = f / corner_hz, on
/// a buffer padded with zeros on both sides (the acausal filter's response spreads about
/// order / corner seconds each way). The velocity and displacement come from the same filtered
/// spectrum (V = A/(jw), D = -A/w^2), so they are the filtered motion's own, including what the
/// filter spread before the record's start; all three are cut back to the record's span.
/// Integrating the cut acceleration from rest instead would turn the velocity the filter put
/// before t = 0 into a displacement drift. Throws std::invalid_argument for corner_hz <= 0 or
/// at/above Nyquist, order outside 1..16 or dt <= 0.
[[nodiscard]] Motion highpass_zero_phase(std::span<const double> accel, double dt_s,
                                         double corner_hz, int order = 4);

/// Quintic smoothstep s^3 (10 - 15 s + 6 s^2): 0 -> 1 on [0, 1] with zero first and second
/// derivatives at both ends. Returns {w, dw/ds, d2w/ds2}.
struct TaperValue {
  double w, dw, d2w;
};
[[nodiscard]] TaperValue smoothstep5(double s) noexcept;

/// The one rest-to-rest fade policy of ShakeLab: the displacement d (integrated from rest) is
/// multiplied by a window w that rises over taper_s at the start and falls over taper_s at the
/// end (smoothstep5), and the acceleration becomes (w d)'' = w a + 2 w' v + w'' d. The result's
/// displacement, velocity and acceleration start and end at exactly zero (to the
/// discretisation of the integral) and equal the input's where w = 1. A record that already
/// rests at both ends is changed only by its motion inside the tapers.
/// Throws std::invalid_argument unless 0 < taper_s and 2 * taper_s <= duration.
[[nodiscard]] std::vector<double> rest_to_rest_taper(std::span<const double> accel, double dt_s,
                                                     double taper_s);
/// The same fade of a motion whose velocity and displacement are given (e.g. high-passed).
[[nodiscard]] std::vector<double> rest_to_rest_taper(const Motion& motion, double dt_s,
                                                     double taper_s);

/// Largest |v| and |d| at the two ends of an acceleration's integral from rest, relative to the
/// peak |v| and |d| (0 when those are 0): how far a record is from resting at both ends.
struct EndMotion {
  double velocity_rel = 0.0;
  double displacement_rel = 0.0;
};
[[nodiscard]] EndMotion end_motion(std::span<const double> accel, double dt_s);

struct ConditioningOptions {
  Baseline baseline = Baseline::kLinear;
  std::optional<double> highpass_hz;  ///< none = no high-pass
  int highpass_order = 4;
  double taper_s = 1.0;  ///< 0 = no taper
};

/// Steps 1-3 with the given options. Throws std::invalid_argument as the steps do.
[[nodiscard]] std::vector<double> condition_record(std::span<const double> accel, double dt_s,
                                                   const ConditioningOptions& options);

/// What "highpass_hz": "auto" must keep the record inside.
struct TableEnvelope {
  double max_displacement_m = 0.14;
  double max_velocity_m_s = 1.2;
  double margin = 0.9;          ///< the conditioned peaks must stay below margin * limit
  double min_corner_hz = 0.05;  ///< the search range of the corner
  double max_corner_hz = 5.0;
};

/// Peak displacement and velocity of a conditioned record (integral from rest).
struct MotionPeaks {
  double displacement_m = 0.0;
  double velocity_m_s = 0.0;
};
[[nodiscard]] MotionPeaks motion_peaks(std::span<const double> accel, double dt_s);

/// Result of the corner search.
struct AutoCorner {
  bool feasible = false;   ///< a corner in [min, max] keeps the record inside the envelope
  double corner_hz = 0.0;  ///< the lowest such corner (to 0.5 %), or max_corner_hz if none
  MotionPeaks peaks;       ///< of the record conditioned with corner_hz
  int evaluations = 0;
};

/// The lowest high-pass corner in [env.min_corner_hz, env.max_corner_hz] whose conditioned
/// record (options, with highpass_hz replaced) has peak displacement and velocity at or below
/// env.margin times the limits. Bisection on log(corner): the peaks fall as the corner rises
/// (not strictly for every record, so the answer is verified, never assumed).
[[nodiscard]] AutoCorner choose_highpass(std::span<const double> accel, double dt_s,
                                         const ConditioningOptions& options,
                                         const TableEnvelope& env);

/// What the conditioning cost (reference_summary.conditioning).
struct ConditioningCost {
  double rms_accel_change_rel = 0.0;      ///< rms(conditioned) / rms(original) - 1
  double accel_difference_rms_rel = 0.0;  ///< rms(conditioned - original) / rms(original)
  /// Largest |Sa_c / Sa_o - 1| of the 5 %-damped pseudo-acceleration spectra over the log
  /// grid from f_lo_hz to f_hi_hz (0 when f_lo >= f_hi), and where it is.
  double spectrum_change_max_rel = 0.0;
  double spectrum_change_at_hz = 0.0;
};
[[nodiscard]] ConditioningCost conditioning_cost(std::span<const double> original,
                                                 std::span<const double> conditioned, double dt_s,
                                                 double f_lo_hz, double f_hi_hz);

}  // namespace shakelab::signal

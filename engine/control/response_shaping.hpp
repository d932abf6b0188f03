#pragma once
/// @file ShakeLab's improved variant (issue 8): how the identified force IF is prepared before
/// the drive calculation (Section 3.3). Off-line (allocates).
#include "engine/sysid/identification_result.hpp"

namespace shakelab::control {

struct ResponseShaping {
  /// Time advance of the drive in control periods, as exp(+j w advance dt) on the IF. The FL
  /// law of Eq 19 can only act on the force derivative from the next step on (the command is
  /// held over the step and the spool reaches its target at the step's end), so the drive is
  /// asked for one step ahead of the instant it is read.
  double advance_samples = 1.0;
  /// Frequency smoothing of the IF above smoothing_from_hz: a complex moving average over
  /// +/- smoothing_rel_halfwidth * f (constant relative bandwidth). Above the building's modes
  /// the IF is smooth (mass line plus the tail of the modes), while the noisy identification
  /// scatters from bin to bin (SNR-limited at 40-80 Hz); averaging M bins divides the scatter
  /// by about sqrt(M). 0 disables.
  double smoothing_rel_halfwidth = 0.03;
  double smoothing_from_hz = 20.0;  ///< fully smoothed above 1.25x this, plain below 0.75x
};

/// The IF (response.inv) advanced and smoothed as described; af/frf/coherence are copied
/// unchanged. Throws std::invalid_argument for a negative advance or half-width.
[[nodiscard]] sysid::FrequencyResponse shape_response(const sysid::FrequencyResponse& response,
                                                      double dt_s, const ResponseShaping& s);

}  // namespace shakelab::control

#pragma once
/// @file ShakeLab's improved variant (issue 8, parameters exposed in issue 19): how the
/// identified force IF is prepared before the drive calculation (Section 3.3). Off-line
/// (allocates).
#include "engine/control/controller_config.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::control {

/// Kept under its old name: the shaping parameters live in ControllerConfig::if_shaping.
using ResponseShaping = IfShaping;

/// Throws std::invalid_argument naming the offending values unless advance_samples,
/// smoothing_rel_halfwidth and smoothing_from_hz are finite and >= 0, the half-width is at
/// most 0.5 and fit_order is 0 or 2.
void validate(const IfShaping& s);

/// The IF (response.inv) advanced and smoothed as `s` describes; af/frf/coherence are copied
/// unchanged. Bins where the IF is zero (outside the identified band) are neither smoothed nor
/// used by their neighbours. With coherence weighting, the weight of bin i is
/// gamma_i^2 / (1 - gamma_i^2) (gamma^2 capped at 1 - 1e-6, so a noise-free identification
/// weighs its bins equally). Throws std::invalid_argument for bad parameters or dt_s <= 0.
[[nodiscard]] sysid::FrequencyResponse shape_response(const sysid::FrequencyResponse& response,
                                                      double dt_s, const IfShaping& s);

}  // namespace shakelab::control

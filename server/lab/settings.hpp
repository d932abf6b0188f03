#pragma once
/// @file What the configuration means for validation and for every job's limits.
#include "api/identification_request.hpp"
#include "api/spec.hpp"
#include "engine/rt/interlocks.hpp"
#include "server/config/config.hpp"

namespace shakelab::server::lab {

/// The limits a spec is checked against: control period, valve and stroke limits, the
/// actuator's acceleration limit, the fades, defaults of the controller block.
[[nodiscard]] api::SpecLimits spec_limits(const Config& cfg);
[[nodiscard]] api::IdentificationLimits identification_limits(const Config& cfg);
/// The interlock limits of every job (a run adds its spec's RMS abort threshold).
[[nodiscard]] rt::InterlockLimits interlock_limits(const Config& cfg);
/// Cycles a job may run past its setpoints (abort fade, centering), for the memory estimates.
[[nodiscard]] std::size_t settle_cycles(const Config& cfg);

}  // namespace shakelab::server::lab

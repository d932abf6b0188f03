#pragma once
/// @file One loop sample as the telemetry hub receives it: the loop's own rt::TelemetrySample,
/// handed on by the pump thread straight from the loop's ring (no copy into a second struct).
#include "engine/rt/telemetry.hpp"

namespace shakelab::server::telemetry {

using Sample = rt::TelemetrySample;

/// The signals every frame carries, in frame order.
inline constexpr const char* kSignalNames[] = {"aref", "a", "err", "x", "dp", "ysp", "u"};
inline constexpr int kSignalCount = 7;

}  // namespace shakelab::server::telemetry

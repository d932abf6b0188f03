#pragma once
/// @file One loop sample as the telemetry hub receives it (copied out of the loop's ring by
/// the lab's pump thread).
#include <cstdint>

namespace shakelab::server::telemetry {

struct Sample {
  double t_s;
  double aref, a, err, x, dp, ysp, u;
  double rms_error_m_s2;  ///< running RMS acceleration error of the job so far
};

/// The signals every frame carries, in frame order.
inline constexpr const char* kSignalNames[] = {"aref", "a", "err", "x", "dp", "ysp", "u"};
inline constexpr int kSignalCount = 7;

}  // namespace shakelab::server::telemetry

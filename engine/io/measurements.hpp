#pragma once
/// @file What a controller can see of the table: one sample of every sensor, in SI units,
/// and the health of the path that brought it.
#include <cstdint>

namespace shakelab::io {

struct Measurements {
  double t_s = 0.0;          ///< time of the sample
  double x_m = 0.0;          ///< table (rod) displacement
  double a_m_s2 = 0.0;       ///< table acceleration
  double spool_m = 0.0;      ///< servovalve main-stage spool position
  double p1_pa = 0.0;        ///< chamber 1 pressure
  double p2_pa = 0.0;        ///< chamber 2 pressure
  double ps_pa = 0.0;        ///< supply pressure at the manifold
  double pr_pa = 0.0;        ///< return pressure at the manifold
  double load_cell_n = 0.0;  ///< F_p of Eq 22: force measured between rod tip and table
  double valve_cmd_v = 0.0;  ///< the servovalve command last written (after saturation)
  /// Cycles since the sensors were last sampled: 0 on the simulator and for every fresh
  /// reading of a hardware link; n > 0 when the link delivered nothing for n cycles and
  /// these are the last good values again, flagged (and counted by the plant).
  std::uint32_t stale_cycles = 0;
  /// The I/O path has failed (too many cycles without a reading, the unit's watchdog, a lost
  /// session): the interlocks trip `io`. Latched by the plant until its next reset().
  bool io_fault = false;
};

}  // namespace shakelab::io

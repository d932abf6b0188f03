#pragma once
/// @file What a controller can see of the table: one sample of every sensor, in SI units.

namespace shakelab::io {

struct Measurements {
  double t_s = 0.0;           ///< time of the sample
  double x_m = 0.0;           ///< table (rod) displacement
  double a_m_s2 = 0.0;        ///< table acceleration
  double spool_m = 0.0;       ///< servovalve main-stage spool position
  double p1_pa = 0.0;         ///< chamber 1 pressure
  double p2_pa = 0.0;         ///< chamber 2 pressure
  double ps_pa = 0.0;         ///< supply pressure at the manifold
  double pr_pa = 0.0;         ///< return pressure at the manifold
  double load_cell_n = 0.0;   ///< F_p of Eq 22: force measured between rod tip and table
  double valve_cmd_v = 0.0;   ///< the servovalve command last written (after saturation)
};

}  // namespace shakelab::io

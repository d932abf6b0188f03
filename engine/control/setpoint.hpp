#pragma once
/// @file One sample of everything a cycle controller is asked to follow. Prepared off the
/// real-time thread as buffers; the loop hands one sample a cycle to the controller, already
/// scaled by the spec level and the fade-in/fade-out envelope.

namespace shakelab::control {

struct Setpoint {
  double a_ref_m_s2 = 0.0;  ///< reference table acceleration
  double d_ref_m = 0.0;     ///< reference displacement (integrated without drift, off-loop)
  double v_ref_m_s = 0.0;   ///< reference velocity
  double dp_des_n_s = 0.0;  ///< FL drive: desired pressure-force time derivative Aw*dP/dt
  double u_ff_v = 0.0;      ///< feed-forward servovalve voltage (classical, open loop, excitation)
};

}  // namespace shakelab::control

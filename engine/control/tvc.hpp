#pragma once
/// @file Three-variable controller, paper Eq 24, acting in parallel with the FL drive.
#include "engine/control/controller_config.hpp"

namespace shakelab::control {

/// Eq 24: u_TVC = Kd (d_ref - x) + Kv (v_ref - v) + Ka (a_ref - a), gains in V/m, V/(m/s),
/// V/(m/s^2); the result (V) is added to u_FL at the servovalve input. Pure, RT-safe.
[[nodiscard]] constexpr double tvc_voltage(const TvcGains& g, double d_ref_m, double v_ref_m_s,
                                           double a_ref_m_s2, double x_m, double v_m_s,
                                           double a_m_s2) noexcept {
  return g.kd * (d_ref_m - x_m) + g.kv * (v_ref_m_s - v_m_s) + g.ka * (a_ref_m_s2 - a_m_s2);
}

}  // namespace shakelab::control

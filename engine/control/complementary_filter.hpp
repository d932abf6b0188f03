#pragma once
/// @file Table velocity from measured displacement and acceleration (paper refs 24-25): a
/// second-order complementary filter. Below the crossover the estimate follows d/dt of the
/// displacement sensor, above it the integral of the accelerometer, so neither the
/// accelerometer's offset/low-frequency noise nor the displacement sensor's high-frequency noise
/// differentiated reaches the velocity. The simulator's state is never used.

namespace shakelab::control {

/// Observer of the double integrator x'' = a driven by the measured acceleration and corrected
/// by the measured displacement:
///   V_hat = [(s + 2 zeta w) A + w^2 s X] / (s^2 + 2 zeta w s + w^2),
/// so for consistent x and a (a = x'') the estimate equals the true velocity at every
/// frequency (complementary), and w = 2 pi crossover_hz sets where the two sensors hand over.
/// Discretised with a trapezoidal predictor on a (exact for piecewise-linear acceleration)
/// and a correction by the displacement innovation. RT-safe: noexcept, no allocation.
class ComplementaryVelocityFilter {
 public:
  /// @param dt_s sample period; @param crossover_hz hand-over frequency (2 Hz works for the
  /// paper's table); @param damping_ratio zeta of the observer poles (1/sqrt(2): flat, no
  /// overshoot of the hand-over). Throws std::invalid_argument on non-positive values.
  ComplementaryVelocityFilter(double dt_s, double crossover_hz, double damping_ratio = 0.70710678);
  /// Starts from a known state (at rest at x0 by default). RT-safe.
  void reset(double x0_m = 0.0, double v0_m_s = 0.0, double a0_m_s2 = 0.0) noexcept;
  /// One sample of measured displacement and acceleration; returns the velocity estimate (m/s).
  [[nodiscard]] double update(double x_meas_m, double a_meas_m_s2) noexcept;
  /// One sample without a displacement (its sensor has failed): the acceleration alone is
  /// integrated, the position estimate dead-reckoned. RT-safe.
  double predict(double a_meas_m_s2) noexcept;
  [[nodiscard]] double velocity_m_s() const noexcept { return v_hat_; }
  [[nodiscard]] double position_m() const noexcept { return x_hat_; }

 private:
  double dt_s_;
  double l_x_;  ///< innovation gain of the position, 2 zeta w dt
  double l_v_;  ///< innovation gain of the velocity, w^2 dt
  double x_hat_ = 0.0;
  double v_hat_ = 0.0;
  double a_prev_ = 0.0;
};

}  // namespace shakelab::control

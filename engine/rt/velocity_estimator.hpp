#pragma once
/// @file Table velocity from measured displacement and acceleration, for the interlocks and
/// the centering PD of the abort path. The loop keeps its own estimator rather than asking
/// the job's controller: it must work for every kind of job (open loop and identification
/// have no estimator of their own) and keep working after the controller is dropped.

namespace shakelab::rt {

/// Complementary filter written as a third-order observer of the double integrator driven by
/// the measured acceleration, corrected by the measured displacement, with an accelerometer
/// bias state:
///   e = x - xh,  xh' = vh + 3*wc*e,  vh' = (a - bh) + 3*wc^2*e,  bh' = -wc^3*e.
/// Its error dynamics are (s + wc)^3: low frequencies come from the displacement, high ones
/// from the acceleration, and a constant accelerometer offset ends in bh instead of in the
/// velocity (a second-order filter would leave 2*b/wc of velocity error, 8 mm/s for a
/// 0.05 m/s^2 offset at 2 Hz — enough to defeat a rest detector). Explicit Euler at the
/// control period (wc*dt << 1). RT-safe. A non-finite reading is skipped (a -> bh, no x
/// correction) so that the abort path still has an estimate when one sensor has failed.
class VelocityEstimator {
 public:
  explicit VelocityEstimator(double crossover_hz = 2.0) { set_crossover_hz(crossover_hz); }
  void set_crossover_hz(double hz) noexcept { wc_ = 2.0 * 3.14159265358979323846 * hz; }
  void reset() noexcept {
    initialised_ = false;
    xh_ = vh_ = bh_ = 0.0;
  }
  /// Feeds one sample; returns the velocity estimate (m/s).
  double update(double x_m, double a_m_s2, double dt_s) noexcept {
    const bool x_ok = x_m - x_m == 0.0;  // finite
    const bool a_ok = a_m_s2 - a_m_s2 == 0.0;
    if (!initialised_) {
      if (!x_ok) return vh_;
      xh_ = x_m;
      vh_ = bh_ = 0.0;
      initialised_ = true;
      return vh_;
    }
    const double e = x_ok ? x_m - xh_ : 0.0;
    const double acc = a_ok ? a_m_s2 : bh_;
    xh_ += dt_s * (vh_ + 3.0 * wc_ * e);
    vh_ += dt_s * (acc - bh_ + 3.0 * wc_ * wc_ * e);
    bh_ -= dt_s * wc_ * wc_ * wc_ * e;
    return vh_;
  }
  [[nodiscard]] double velocity_m_s() const noexcept { return vh_; }
  [[nodiscard]] double displacement_m() const noexcept { return xh_; }
  [[nodiscard]] double accel_bias_m_s2() const noexcept { return bh_; }

 private:
  double wc_ = 0.0;
  double xh_ = 0.0;
  double vh_ = 0.0;
  double bh_ = 0.0;
  bool initialised_ = false;
};

}  // namespace shakelab::rt

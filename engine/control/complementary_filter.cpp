#include "engine/control/complementary_filter.hpp"

#include <numbers>
#include <sstream>
#include <stdexcept>

namespace shakelab::control {

ComplementaryVelocityFilter::ComplementaryVelocityFilter(double dt_s, double crossover_hz,
                                                         double damping_ratio)
    : dt_s_(dt_s) {
  if (!(dt_s > 0.0) || !(crossover_hz > 0.0) || !(damping_ratio > 0.0) ||
      !(crossover_hz * dt_s < 0.05)) {
    std::ostringstream os;
    os << "complementary filter: need dt_s > 0, crossover_hz > 0 well below the sample rate and "
          "damping_ratio > 0; got dt_s="
       << dt_s << ", crossover_hz=" << crossover_hz << ", damping_ratio=" << damping_ratio;
    throw std::invalid_argument(os.str());
  }
  const double w = 2.0 * std::numbers::pi * crossover_hz;
  l_x_ = 2.0 * damping_ratio * w * dt_s;
  l_v_ = w * w * dt_s;
}

void ComplementaryVelocityFilter::reset(double x0_m, double v0_m_s, double a0_m_s2) noexcept {
  x_hat_ = x0_m;
  v_hat_ = v0_m_s;
  a_prev_ = a0_m_s2;
}

double ComplementaryVelocityFilter::update(double x_meas_m, double a_meas_m_s2) noexcept {
  // Predict with the trapezoidal rule on the measured acceleration (exact when a varies
  // linearly over the step; an Euler step would lag the velocity by half a sample of a).
  const double v_pred = v_hat_ + 0.5 * dt_s_ * (a_prev_ + a_meas_m_s2);
  const double x_pred = x_hat_ + 0.5 * dt_s_ * (v_hat_ + v_pred);
  // Correct with the displacement innovation: this is what ties the estimate to the
  // displacement sensor below the crossover and removes the accelerometer's drift.
  const double e = x_meas_m - x_pred;
  x_hat_ = x_pred + l_x_ * e;
  v_hat_ = v_pred + l_v_ * e;
  a_prev_ = a_meas_m_s2;
  return v_hat_;
}

double ComplementaryVelocityFilter::predict(double a_meas_m_s2) noexcept {
  const double v_pred = v_hat_ + 0.5 * dt_s_ * (a_prev_ + a_meas_m_s2);
  x_hat_ += 0.5 * dt_s_ * (v_hat_ + v_pred);
  v_hat_ = v_pred;
  a_prev_ = a_meas_m_s2;
  return v_hat_;
}

}  // namespace shakelab::control

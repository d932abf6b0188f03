#pragma once
/// @file Fourth-order backward difference (paper Eq 21) for the time derivative of a sampled
/// signal, as the spool-dynamics inversion (Eq 20) needs it.
#include <array>

namespace shakelab::control {

/// Eq 21: dy/dt(n) = (3 y[n-4] - 16 y[n-3] + 36 y[n-2] - 48 y[n-1] + 25 y[n]) / (12 dt).
/// Exact for polynomials up to degree 4. RT-safe, pure.
[[nodiscard]] constexpr double bdf4_derivative(double y_n4, double y_n3, double y_n2, double y_n1,
                                               double y_n, double dt_s) noexcept {
  return (3.0 * y_n4 - 16.0 * y_n3 + 36.0 * y_n2 - 48.0 * y_n1 + 25.0 * y_n) / (12.0 * dt_s);
}

/// Streaming Eq 21 over a signal sampled every dt_s. The history starts filled with the value
/// given to reset() (0 by default): a run starts from rest, where the signal's past is constant,
/// so the first derivatives are exact rather than a lower-order start-up. RT-safe: fixed-size
/// state, noexcept.
class Bdf4Differentiator {
 public:
  explicit Bdf4Differentiator(double dt_s = 1e-4) noexcept : dt_s_(dt_s) {}
  void reset(double past_value = 0.0) noexcept { hist_.fill(past_value); }
  /// Pushes y[n] and returns dy/dt at n.
  [[nodiscard]] double update(double y_n) noexcept {
    const double d = bdf4_derivative(hist_[0], hist_[1], hist_[2], hist_[3], y_n, dt_s_);
    hist_[0] = hist_[1];
    hist_[1] = hist_[2];
    hist_[2] = hist_[3];
    hist_[3] = y_n;
    return d;
  }
  [[nodiscard]] double dt_s() const noexcept { return dt_s_; }

 private:
  double dt_s_;
  std::array<double, 4> hist_{};  ///< y[n-4], y[n-3], y[n-2], y[n-1]
};

}  // namespace shakelab::control

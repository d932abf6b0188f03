#include "engine/signal/window.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shakelab::signal {

std::vector<double> hann_window(std::size_t n) {
  std::vector<double> w(n, 1.0);
  if (n < 2) return w;
  const double m = static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / m));
  }
  w.front() = 0.0;
  w.back() = 0.0;
  return w;
}

std::vector<double> tukey_window(std::size_t n, double taper_fraction) {
  if (!(taper_fraction >= 0.0 && taper_fraction <= 1.0)) {
    throw std::invalid_argument("tukey_window: taper_fraction must be in [0, 1], got " +
                                std::to_string(taper_fraction));
  }
  std::vector<double> w(n, 1.0);
  if (n < 2 || taper_fraction == 0.0) return w;
  const double m = static_cast<double>(n - 1);
  const double edge = taper_fraction * m / 2.0;  // samples in each cosine ramp
  for (std::size_t i = 0; i < n; ++i) {
    const double t = std::min(static_cast<double>(i), m - static_cast<double>(i));
    if (t < edge) w[i] = 0.5 * (1.0 - std::cos(std::numbers::pi * t / edge));
  }
  return w;
}

std::vector<double> square_duty_window(std::size_t n, double duty) {
  if (!(duty > 0.0 && duty <= 1.0)) {
    throw std::invalid_argument("square_duty_window: duty must be in (0, 1], got " +
                                std::to_string(duty));
  }
  std::vector<double> w(n, 0.0);
  const auto on = static_cast<std::size_t>(std::llround(duty * static_cast<double>(n)));
  for (std::size_t i = 0; i < on && i < n; ++i) w[i] = 1.0;
  return w;
}

std::vector<double> make_window(std::size_t n, const WindowSpec& spec) {
  switch (spec.kind) {
    case WindowKind::kRectangular:
      return std::vector<double>(n, 1.0);
    case WindowKind::kHann:
      return hann_window(n);
    case WindowKind::kTukey:
      return tukey_window(n, spec.taper_fraction);
  }
  return std::vector<double>(n, 1.0);
}

}  // namespace shakelab::signal

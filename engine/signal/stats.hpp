#pragma once
/// @file Peak and rms of sampled signals. Pure, allocation-free, noexcept: usable anywhere.
#include <cmath>
#include <span>

namespace shakelab::signal {

/// max |x[i]|; 0 for an empty span.
[[nodiscard]] inline double peak_abs(std::span<const double> x) noexcept {
  double p = 0.0;
  for (double v : x) p = std::fmax(p, std::fabs(v));
  return p;
}

/// sqrt(mean(x^2)); 0 for an empty span.
[[nodiscard]] inline double rms(std::span<const double> x) noexcept {
  if (x.empty()) return 0.0;
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

/// rms of a - b over the common length.
[[nodiscard]] inline double rms_difference(std::span<const double> a,
                                           std::span<const double> b) noexcept {
  const std::size_t n = a.size() < b.size() ? a.size() : b.size();
  if (n == 0) return 0.0;
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(n));
}

}  // namespace shakelab::signal

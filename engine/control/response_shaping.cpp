#include "engine/control/response_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace shakelab::control {

sysid::FrequencyResponse shape_response(const sysid::FrequencyResponse& r, double dt_s,
                                        const ResponseShaping& s) {
  if (!(s.advance_samples >= 0.0) || !(s.smoothing_rel_halfwidth >= 0.0) || !(dt_s > 0.0) ||
      !(s.smoothing_from_hz >= 0.0)) {
    std::ostringstream os;
    os << "response shaping: need advance_samples >= 0, smoothing_rel_halfwidth >= 0, "
          "smoothing_from_hz >= 0, dt_s > 0; got "
       << s.advance_samples << ", " << s.smoothing_rel_halfwidth << ", " << s.smoothing_from_hz
       << ", " << dt_s;
    throw std::invalid_argument(os.str());
  }
  sysid::FrequencyResponse out = r;
  const std::size_t n = r.inv.size();
  const double df = r.df_hz();
  if (s.smoothing_rel_halfwidth > 0.0 && df > 0.0) {
    for (std::size_t k = 0; k < n; ++k) {
      const double f = r.freq_hz[k];
      const double lo = 0.75 * s.smoothing_from_hz, hi = 1.25 * s.smoothing_from_hz;
      if (f <= lo || r.inv[k] == std::complex<double>{}) continue;
      const double w = f >= hi ? 1.0 : (f - lo) / (hi - lo);
      const auto half = static_cast<std::ptrdiff_t>(std::floor(s.smoothing_rel_halfwidth * f / df));
      std::complex<double> acc{};
      int count = 0;
      for (std::ptrdiff_t j = -half; j <= half; ++j) {
        const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(k) + j;
        if (i < 0 || i >= static_cast<std::ptrdiff_t>(n)) continue;
        // Bins outside the band (IF zero) are not averaged in: they are not estimates.
        if (r.inv[static_cast<std::size_t>(i)] == std::complex<double>{}) continue;
        acc += r.inv[static_cast<std::size_t>(i)];
        ++count;
      }
      if (count > 0) out.inv[k] = (1.0 - w) * r.inv[k] + w * acc / static_cast<double>(count);
    }
  }
  if (s.advance_samples > 0.0) {
    for (std::size_t k = 0; k < n; ++k) {
      const double ph = 2.0 * std::numbers::pi * r.freq_hz[k] * s.advance_samples * dt_s;
      out.inv[k] *= std::polar(1.0, ph);
    }
  }
  return out;
}

}  // namespace shakelab::control

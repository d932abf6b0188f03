#include "engine/control/response_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace shakelab::control {

void validate(const IfShaping& s) {
  const bool ok = std::isfinite(s.advance_samples) && s.advance_samples >= 0.0 &&
                  std::isfinite(s.smoothing_rel_halfwidth) && s.smoothing_rel_halfwidth >= 0.0 &&
                  s.smoothing_rel_halfwidth <= 0.5 && std::isfinite(s.smoothing_from_hz) &&
                  s.smoothing_from_hz >= 0.0 && (s.fit_order == 0 || s.fit_order == 2);
  if (!ok) {
    std::ostringstream os;
    os << "IF shaping: need advance_samples >= 0, 0 <= smoothing_rel_halfwidth <= 0.5, "
          "smoothing_from_hz >= 0 (all finite) and fit_order 0 or 2; got "
       << s.advance_samples << ", " << s.smoothing_rel_halfwidth << ", " << s.smoothing_from_hz
       << ", " << s.fit_order;
    throw std::invalid_argument(os.str());
  }
}

namespace {

using cd = std::complex<double>;

// Weighted local polynomial estimate at bin k from bins [k-half, k+half] with weights w_i:
// order 0 is the weighted mean; order 2 the value at k of the weighted least-squares parabola
// in (i - k). Bins with weight 0 do not take part. Falls back to the mean when the parabola's
// normal matrix is singular (too few bins).
cd local_fit(const std::vector<cd>& h, const std::vector<double>& w, std::ptrdiff_t k,
             std::ptrdiff_t half, int order) {
  const auto n = static_cast<std::ptrdiff_t>(h.size());
  double s[5] = {0, 0, 0, 0, 0};  // sum w x^p, p = 0..4
  cd t[3] = {0.0, 0.0, 0.0};      // sum w x^p h, p = 0..2
  for (std::ptrdiff_t i = std::max<std::ptrdiff_t>(0, k - half); i <= std::min(n - 1, k + half);
       ++i) {
    const double wi = w[static_cast<std::size_t>(i)];
    if (!(wi > 0.0)) continue;
    const double x =
        static_cast<double>(i - k) / static_cast<double>(std::max<std::ptrdiff_t>(half, 1));
    double xp = wi;
    for (int p = 0; p < 5; ++p) {
      s[p] += xp;
      if (p < 3) t[p] += xp * h[static_cast<std::size_t>(i)];
      xp *= x;
    }
  }
  if (!(s[0] > 0.0)) return h[static_cast<std::size_t>(k)];
  if (order == 2) {
    // Normal equations [[s0 s1 s2][s1 s2 s3][s2 s3 s4]] c = t; c0 by Cramer's rule.
    const double det = s[0] * (s[2] * s[4] - s[3] * s[3]) - s[1] * (s[1] * s[4] - s[3] * s[2]) +
                       s[2] * (s[1] * s[3] - s[2] * s[2]);
    const double scale = s[0] * s[2] * s[4];
    if (std::abs(det) > 1e-9 * std::abs(scale) && scale != 0.0) {
      const cd num = t[0] * (s[2] * s[4] - s[3] * s[3]) - s[1] * (t[1] * s[4] - s[3] * t[2]) +
                     s[2] * (t[1] * s[3] - s[2] * t[2]);
      return num / det;
    }
  }
  return t[0] / s[0];
}

}  // namespace

sysid::FrequencyResponse shape_response(const sysid::FrequencyResponse& r, double dt_s,
                                        const IfShaping& s) {
  validate(s);
  if (!(dt_s > 0.0)) {
    std::ostringstream os;
    os << "IF shaping: dt_s must be > 0, got " << dt_s;
    throw std::invalid_argument(os.str());
  }
  sysid::FrequencyResponse out = r;
  const std::size_t n = r.inv.size();
  const double df = r.df_hz();
  if (s.smoothing_rel_halfwidth > 0.0 && df > 0.0) {
    std::vector<double> w(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      // Bins outside the band (IF zero) are not estimates and take no part.
      if (r.inv[i] == cd{}) continue;
      if (!s.coherence_weighted || r.coherence.size() != n) {
        w[i] = 1.0;
        continue;
      }
      const double g2 = std::clamp(r.coherence[i], 0.0, 1.0 - 1e-6);
      w[i] = g2 / (1.0 - g2);
    }
    const double lo = 0.75 * s.smoothing_from_hz, hi = 1.25 * s.smoothing_from_hz;
    for (std::size_t k = 0; k < n; ++k) {
      const double f = r.freq_hz[k];
      if (f <= lo || r.inv[k] == cd{}) continue;
      const double blend = f >= hi ? 1.0 : (f - lo) / (hi - lo);
      const auto half = static_cast<std::ptrdiff_t>(std::floor(s.smoothing_rel_halfwidth * f / df));
      if (half < 1) continue;
      const cd fit = local_fit(r.inv, w, static_cast<std::ptrdiff_t>(k), half, s.fit_order);
      out.inv[k] = (1.0 - blend) * r.inv[k] + blend * fit;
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

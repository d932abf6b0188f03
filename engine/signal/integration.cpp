#include "engine/signal/integration.hpp"

#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::signal {

IntegratedMotion integrate_band_limited(const std::vector<double>& accel, double dt_s,
                                        double band_lo_hz, double band_hi_hz) {
  if (accel.empty() || !(dt_s > 0.0) || !(band_lo_hz >= 0.0 && band_hi_hz > band_lo_hz)) {
    std::ostringstream os;
    os << "integrate_band_limited: need samples, dt_s > 0 and 0 <= lo < hi; got n = "
       << accel.size() << ", dt_s = " << dt_s << ", band " << band_lo_hz << " .. " << band_hi_hz;
    throw std::invalid_argument(os.str());
  }
  const std::size_t n = accel.size();
  const std::size_t np = next_fast_size(2 * n);
  RealFft fft(np);
  std::vector<double> buf(np, 0.0);
  std::copy(accel.begin(), accel.end(), buf.begin());
  std::vector<std::complex<double>> a(fft.bins()), v(fft.bins()), d(fft.bins());
  fft.forward(buf.data(), a.data());
  const double df = 1.0 / (static_cast<double>(np) * dt_s);
  const std::complex<double> j(0.0, 1.0);
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    if (k == 0 || f < band_lo_hz || f > band_hi_hz) {
      v[k] = d[k] = 0.0;
      continue;
    }
    const double w = 2.0 * std::numbers::pi * f;
    v[k] = a[k] / (j * w);
    d[k] = -a[k] / (w * w);
  }
  IntegratedMotion out;
  fft.inverse(v.data(), buf.data());
  out.velocity.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  fft.inverse(d.data(), buf.data());
  out.displacement.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  return out;
}

ReferenceStats reference_stats(const std::vector<double>& accel, double dt_s, double band_lo_hz,
                               double band_hi_hz) {
  const IntegratedMotion m = integrate_band_limited(accel, dt_s, band_lo_hz, band_hi_hz);
  ReferenceStats s;
  s.peak_accel_m_s2 = peak_abs(accel);
  s.rms_accel_m_s2 = rms(accel);
  s.peak_velocity_m_s = peak_abs(m.velocity);
  s.peak_displacement_m = peak_abs(m.displacement);
  return s;
}

}  // namespace shakelab::signal

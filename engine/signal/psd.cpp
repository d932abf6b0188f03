#include "engine/signal/psd.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"

namespace shakelab::signal {

Psd welch_psd(std::span<const double> x, double dt_s, double resolution_hz) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !(resolution_hz > 0.0) ||
      !std::isfinite(resolution_hz)) {
    std::ostringstream os;
    os << "welch_psd: need dt_s > 0 and resolution_hz > 0, got " << dt_s << ", " << resolution_hz;
    throw std::invalid_argument(os.str());
  }
  const double len = std::round(1.0 / (resolution_hz * dt_s));
  if (!(len >= 2.0) || len > static_cast<double>(x.size())) {
    std::ostringstream os;
    os << "welch_psd: a resolution of " << resolution_hz << " Hz needs segments of " << len
       << " samples (" << len * dt_s << " s); the record has " << x.size() << " ("
       << static_cast<double>(x.size()) * dt_s << " s)";
    throw std::invalid_argument(os.str());
  }
  const auto n = static_cast<std::size_t>(len);
  const std::size_t hop = std::max<std::size_t>(1, n / 2);
  // Periodic Hann: the 50 %-overlapped windows then sum to a constant (no line is favoured).
  std::vector<double> w(n);
  double sw2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] =
        0.5 *
        (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n)));
    sw2 += w[i] * w[i];
  }
  RealFft fft(n);
  std::vector<double> seg(n);
  std::vector<std::complex<double>> spec(fft.bins());
  Psd p;
  p.segment = n;
  p.df_hz = 1.0 / (static_cast<double>(n) * dt_s);
  p.density.assign(fft.bins(), 0.0);
  for (std::size_t start = 0; start + n <= x.size(); start += hop) {
    double mean = 0.0;
    for (std::size_t i = 0; i < n; ++i) mean += x[start + i];
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) seg[i] = (x[start + i] - mean) * w[i];
    fft.forward(seg.data(), spec.data());
    for (std::size_t k = 0; k < spec.size(); ++k) p.density[k] += std::norm(spec[k]);
    ++p.segments;
  }
  const double fs = 1.0 / dt_s;
  for (std::size_t k = 0; k < p.density.size(); ++k) {
    const bool edge = k == 0 || (n % 2 == 0 && k == n / 2);
    p.density[k] *= (edge ? 1.0 : 2.0) / (fs * sw2 * static_cast<double>(p.segments));
  }
  p.freq_hz.resize(p.density.size());
  for (std::size_t k = 0; k < p.freq_hz.size(); ++k)
    p.freq_hz[k] = static_cast<double>(k) * p.df_hz;
  return p;
}

}  // namespace shakelab::signal

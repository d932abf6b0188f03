#include "engine/sysid/spectral.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shakelab::sysid {

SpectralAccumulator::SpectralAccumulator(std::size_t block_len, double dt_s)
    : n_(block_len), dt_s_(dt_s), fft_(block_len < 2 ? 2 : block_len) {
  if (block_len < 2 || !(dt_s > 0.0)) {
    std::ostringstream os;
    os << "SpectralAccumulator: need block_len >= 2 and dt_s > 0, got " << block_len << ", "
       << dt_s;
    throw std::invalid_argument(os.str());
  }
  const std::size_t b = fft_.bins();
  x_.assign(b, 0.0);
  y_.assign(b, 0.0);
  sxx_.assign(b, 0.0);
  syy_.assign(b, 0.0);
  sxy_.assign(b, 0.0);
}

void SpectralAccumulator::add_block(const double* x, const double* y) noexcept {
  fft_.forward(x, x_.data());
  fft_.forward(y, y_.data());
  add_spectra(x_.data(), y_.data());
}

void SpectralAccumulator::add_spectra(const std::complex<double>* x,
                                      const std::complex<double>* y) noexcept {
  for (std::size_t k = 0; k < sxx_.size(); ++k) {
    sxx_[k] += std::norm(x[k]);
    syy_[k] += std::norm(y[k]);
    sxy_[k] += std::conj(x[k]) * y[k];
  }
  ++blocks_;
}

CrossSpectra SpectralAccumulator::result() const {
  if (blocks_ == 0) throw std::logic_error("SpectralAccumulator::result: no block added");
  CrossSpectra s;
  const double inv = 1.0 / blocks_;
  s.gxx.resize(sxx_.size());
  s.gyy.resize(syy_.size());
  s.gxy.resize(sxy_.size());
  for (std::size_t k = 0; k < sxx_.size(); ++k) {
    s.gxx[k] = sxx_[k] * inv;
    s.gyy[k] = syy_[k] * inv;
    s.gxy[k] = sxy_[k] * inv;
  }
  s.blocks = blocks_;
  s.df_hz = 1.0 / (static_cast<double>(n_) * dt_s_);
  return s;
}

std::vector<std::complex<double>> h1(const CrossSpectra& s) {
  std::vector<std::complex<double>> h(s.gxx.size(), 0.0);
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (s.gxx[k] > 0.0) h[k] = s.gxy[k] / s.gxx[k];
  }
  return h;
}

std::vector<std::complex<double>> h2(const CrossSpectra& s) {
  std::vector<std::complex<double>> h(s.gxx.size(), 0.0);
  for (std::size_t k = 0; k < h.size(); ++k) {
    const std::complex<double> gyx = std::conj(s.gxy[k]);
    if (std::abs(gyx) > 0.0) h[k] = s.gyy[k] / gyx;
  }
  return h;
}

std::vector<std::complex<double>> hv(const CrossSpectra& s, double kappa) {
  if (!(kappa > 0.0)) {
    std::ostringstream os;
    os << "hv: noise ratio kappa must be > 0, got " << kappa;
    throw std::invalid_argument(os.str());
  }
  std::vector<std::complex<double>> h(s.gxx.size(), 0.0);
  for (std::size_t k = 0; k < h.size(); ++k) {
    const std::complex<double> gyx = std::conj(s.gxy[k]);
    if (!(std::abs(gyx) > 0.0)) continue;
    const double d = s.gyy[k] - kappa * s.gxx[k];
    // The root form cancels badly when d < 0 and |Gxy| is small: use the conjugate form
    // 2*kappa*|Gxy|^2 / (sqrt(d^2+4k|Gxy|^2) - d), algebraically identical.
    const double r = std::sqrt(d * d + 4.0 * kappa * std::norm(s.gxy[k]));
    const double num = d >= 0.0 ? d + r : 4.0 * kappa * std::norm(s.gxy[k]) / (r - d);
    h[k] = num / (2.0 * gyx);
  }
  return h;
}

std::vector<double> coherence(const CrossSpectra& s) {
  std::vector<double> c(s.gxx.size(), 0.0);
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double den = s.gxx[k] * s.gyy[k];
    if (den > 0.0) c[k] = std::min(1.0, std::norm(s.gxy[k]) / den);
  }
  return c;
}

}  // namespace shakelab::sysid

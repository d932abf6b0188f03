#include "engine/control/drive.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace shakelab::control {

std::vector<std::complex<double>> interpolate_response(std::span<const double> freq_hz,
                                                       std::span<const std::complex<double>> h,
                                                       std::size_t bins, double df_hz) {
  if (freq_hz.size() != h.size() || freq_hz.empty() || !(df_hz > 0.0)) {
    std::ostringstream os;
    os << "interpolate_response: " << freq_hz.size() << " frequencies for " << h.size()
       << " values, df_hz=" << df_hz;
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 1; i < freq_hz.size(); ++i) {
    if (!(freq_hz[i] > freq_hz[i - 1])) {
      std::ostringstream os;
      os << "interpolate_response: grid not increasing at index " << i << " (" << freq_hz[i - 1]
         << " Hz then " << freq_hz[i] << " Hz)";
      throw std::invalid_argument(os.str());
    }
  }
  std::vector<std::complex<double>> out(bins, {0.0, 0.0});
  std::size_t j = 0;
  for (std::size_t k = 1; k < bins; ++k) {
    const double f = static_cast<double>(k) * df_hz;
    if (f < freq_hz.front() || f > freq_hz.back()) continue;
    while (j + 1 < freq_hz.size() && freq_hz[j + 1] < f) ++j;
    if (j + 1 >= freq_hz.size()) {
      out[k] = h[j];
      continue;
    }
    const double w = (f - freq_hz[j]) / (freq_hz[j + 1] - freq_hz[j]);
    out[k] = h[j] + (h[j + 1] - h[j]) * std::clamp(w, 0.0, 1.0);
  }
  return out;
}

namespace {
std::size_t fft_size_for(std::size_t n, DriveConvolution c) {
  if (n < 2) {
    throw std::invalid_argument("SpectralFilter: need at least 2 samples, got " +
                                std::to_string(n));
  }
  return c == DriveConvolution::kCircular ? n : signal::next_fast_size(2 * n);
}
}  // namespace

SpectralFilter::SpectralFilter(std::size_t n_samples, double dt_s, DriveConvolution convolution)
    : n_(n_samples),
      dt_s_(dt_s),
      df_hz_(0.0),
      fft_(fft_size_for(n_samples, convolution)),
      h_(fft_.bins(), {0.0, 0.0}),
      spectrum_(fft_.bins()),
      work_(fft_.size(), 0.0) {
  if (!(dt_s > 0.0)) {
    std::ostringstream os;
    os << "SpectralFilter: dt_s must be > 0, got " << dt_s;
    throw std::invalid_argument(os.str());
  }
  df_hz_ = 1.0 / (static_cast<double>(fft_.size()) * dt_s_);
}

void SpectralFilter::set_response(std::span<const double> freq_hz,
                                  std::span<const std::complex<double>> h) {
  h_ = interpolate_response(freq_hz, h, fft_.bins(), df_hz_);
}

void SpectralFilter::apply(const double* in, double* out) noexcept {
  std::copy(in, in + n_, work_.begin());
  std::fill(work_.begin() + static_cast<std::ptrdiff_t>(n_), work_.end(), 0.0);
  fft_.forward(work_.data(), spectrum_.data());
  for (std::size_t k = 0; k < spectrum_.size(); ++k) spectrum_[k] *= h_[k];
  fft_.inverse(spectrum_.data(), work_.data());
  std::copy(work_.begin(), work_.begin() + static_cast<std::ptrdiff_t>(n_), out);
}

std::vector<double> SpectralFilter::apply(std::span<const double> in) {
  if (in.size() != n_) {
    std::ostringstream os;
    os << "SpectralFilter::apply: expected " << n_ << " samples, got " << in.size();
    throw std::invalid_argument(os.str());
  }
  std::vector<double> out(n_);
  apply(in.data(), out.data());
  return out;
}

std::vector<double> fl_drive(std::span<const double> a_ref_m_s2, double dt_s,
                             const sysid::FrequencyResponse& force_response,
                             DriveConvolution convolution) {
  SpectralFilter f(a_ref_m_s2.size(), dt_s, convolution);
  f.set_response(force_response.freq_hz, force_response.inv);
  return f.apply(a_ref_m_s2);
}

namespace {
void check_same(std::size_t n, std::size_t m, const char* what) {
  if (n != m) {
    std::ostringstream os;
    os << "setpoints: " << what << " has " << m << " samples, a_ref has " << n;
    throw std::invalid_argument(os.str());
  }
}
}  // namespace

std::vector<Setpoint> make_fl_setpoints(std::span<const double> a_ref_m_s2,
                                        std::span<const double> v_ref_m_s,
                                        std::span<const double> d_ref_m,
                                        std::span<const double> dp_des_n_s) {
  const std::size_t n = a_ref_m_s2.size();
  check_same(n, v_ref_m_s.size(), "v_ref");
  check_same(n, d_ref_m.size(), "d_ref");
  check_same(n, dp_des_n_s.size(), "dp_des");
  std::vector<Setpoint> sp(n);
  for (std::size_t i = 0; i < n; ++i) {
    sp[i].a_ref_m_s2 = a_ref_m_s2[i];
    sp[i].v_ref_m_s = v_ref_m_s[i];
    sp[i].d_ref_m = d_ref_m[i];
    sp[i].dp_des_n_s = dp_des_n_s[i];
  }
  return sp;
}

std::vector<Setpoint> make_feedforward_setpoints(std::span<const double> a_ref_m_s2,
                                                 std::span<const double> u_ff_v) {
  check_same(a_ref_m_s2.size(), u_ff_v.size(), "u_ff");
  std::vector<Setpoint> sp(a_ref_m_s2.size());
  for (std::size_t i = 0; i < sp.size(); ++i) {
    sp[i].a_ref_m_s2 = a_ref_m_s2[i];
    sp[i].u_ff_v = u_ff_v[i];
  }
  return sp;
}

}  // namespace shakelab::control

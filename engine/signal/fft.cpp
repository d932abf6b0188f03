#include "engine/signal/fft.hpp"

#include <fftw3.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace shakelab::signal {

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

RealFft::RealFft(std::size_t n) : n_(n) {
  if (n == 0) throw std::invalid_argument("RealFft: size must be >= 1, got 0");
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  real_ = static_cast<double*>(fftw_malloc(sizeof(double) * n_));
  auto* c = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * bins()));
  complex_ = c;
  if (real_ == nullptr || c == nullptr) {
    fftw_free(real_);
    fftw_free(c);
    real_ = nullptr;
    complex_ = nullptr;
    throw std::runtime_error("RealFft: cannot allocate buffers of size " + std::to_string(n));
  }
  const int ni = static_cast<int>(n_);
  // ESTIMATE: planning must not scribble on the buffers or take long; sizes here are whole
  // identification blocks (2e5 samples) where MEASURE would cost seconds.
  plan_r2c_ = fftw_plan_dft_r2c_1d(ni, real_, c, FFTW_ESTIMATE);
  plan_c2r_ = fftw_plan_dft_c2r_1d(ni, c, real_, FFTW_ESTIMATE);
  if (plan_r2c_ == nullptr || plan_c2r_ == nullptr) {
    // release() takes the lock itself; we hold it here, so destroy inline.
    if (plan_r2c_) fftw_destroy_plan(static_cast<fftw_plan>(plan_r2c_));
    if (plan_c2r_) fftw_destroy_plan(static_cast<fftw_plan>(plan_c2r_));
    fftw_free(real_);
    fftw_free(c);
    plan_r2c_ = plan_c2r_ = nullptr;
    real_ = nullptr;
    complex_ = nullptr;
    throw std::runtime_error("RealFft: FFTW could not plan size " + std::to_string(n));
  }
}

RealFft::~RealFft() { release(); }

void RealFft::release() noexcept {
  if (plan_r2c_ == nullptr && plan_c2r_ == nullptr && real_ == nullptr && complex_ == nullptr) {
    return;
  }
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  if (plan_r2c_) fftw_destroy_plan(static_cast<fftw_plan>(plan_r2c_));
  if (plan_c2r_) fftw_destroy_plan(static_cast<fftw_plan>(plan_c2r_));
  fftw_free(real_);
  fftw_free(complex_);
  plan_r2c_ = plan_c2r_ = nullptr;
  real_ = nullptr;
  complex_ = nullptr;
}

RealFft::RealFft(RealFft&& other) noexcept
    : n_(std::exchange(other.n_, 0)),
      real_(std::exchange(other.real_, nullptr)),
      complex_(std::exchange(other.complex_, nullptr)),
      plan_r2c_(std::exchange(other.plan_r2c_, nullptr)),
      plan_c2r_(std::exchange(other.plan_c2r_, nullptr)) {}

RealFft& RealFft::operator=(RealFft&& other) noexcept {
  if (this != &other) {
    release();
    n_ = std::exchange(other.n_, 0);
    real_ = std::exchange(other.real_, nullptr);
    complex_ = std::exchange(other.complex_, nullptr);
    plan_r2c_ = std::exchange(other.plan_r2c_, nullptr);
    plan_c2r_ = std::exchange(other.plan_c2r_, nullptr);
  }
  return *this;
}

void RealFft::forward(const double* in, std::complex<double>* out) noexcept {
  std::memcpy(real_, in, sizeof(double) * n_);
  fftw_execute(static_cast<fftw_plan>(plan_r2c_));
  // std::complex<double> and fftw_complex are layout-compatible (C++ [complex.numbers]).
  std::memcpy(static_cast<void*>(out), complex_, sizeof(fftw_complex) * bins());
}

void RealFft::inverse(const std::complex<double>* in, double* out) noexcept {
  std::memcpy(complex_, static_cast<const void*>(in), sizeof(fftw_complex) * bins());
  fftw_execute(static_cast<fftw_plan>(plan_c2r_));
  const double scale = 1.0 / static_cast<double>(n_);
  for (std::size_t i = 0; i < n_; ++i) out[i] = real_[i] * scale;
}

std::vector<std::complex<double>> RealFft::forward(const std::vector<double>& in) {
  if (in.size() != n_) {
    throw std::invalid_argument("RealFft::forward: input has " + std::to_string(in.size()) +
                                " samples, plan size is " + std::to_string(n_));
  }
  std::vector<std::complex<double>> out(bins());
  forward(in.data(), out.data());
  return out;
}

std::vector<double> RealFft::inverse(const std::vector<std::complex<double>>& in) {
  if (in.size() != bins()) {
    throw std::invalid_argument("RealFft::inverse: input has " + std::to_string(in.size()) +
                                " bins, plan expects " + std::to_string(bins()));
  }
  std::vector<double> out(n_);
  inverse(in.data(), out.data());
  return out;
}

std::size_t next_fast_size(std::size_t n) {
  if (n <= 1) return 1;
  for (std::size_t m = n;; ++m) {
    std::size_t r = m;
    for (std::size_t p : {2u, 3u, 5u}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

}  // namespace shakelab::signal

#pragma once
/// @file Real-to-complex / complex-to-real FFT of a fixed size over FFTW3, planned once.
///
/// Conventions (used by every spectral computation in ShakeLab):
///  - forward: X[k] = sum_{n=0}^{N-1} x[n] * exp(-j*2*pi*k*n/N), k = 0..N/2  (unnormalised);
///  - inverse: x[n] = (1/N) * sum_{k=0}^{N-1} X[k] * exp(+j*2*pi*k*n/N)      (normalised),
///    using the Hermitian symmetry X[N-k] = conj(X[k]); so inverse(forward(x)) == x.
///  - bin k is the frequency k / (N * dt_s) in Hz.
/// The imaginary parts of X[0] and (N even) X[N/2] are ignored by the inverse.
#include <complex>
#include <cstddef>
#include <mutex>
#include <vector>

namespace shakelab::signal {

/// The one mutex guarding FFTW's planner (fftw_plan_* and fftw_destroy_plan are not
/// thread-safe; fftw_execute* is). Anyone creating FFTW plans directly must hold it.
std::mutex& fftw_planner_mutex();

/// A pair of FFTW plans (r2c and c2r) of size N with their own aligned work buffers.
///
/// Plans are made in the constructor (FFTW_ESTIMATE: no measurement run, deterministic, fast
/// to plan for any N), under fftw_planner_mutex(). forward()/inverse() copy through the
/// internal buffers, so the caller's arrays need no particular alignment, the input of
/// inverse() is not destroyed (FFTW's c2r overwrites its input), and in/out may not alias
/// only in the sense that they are distinct arrays of the stated lengths.
///
/// RT-safety: forward()/inverse() allocate nothing, take no lock and are noexcept; one
/// instance must not be used by two threads at once (the buffers are shared). Construction
/// and destruction allocate and lock: do them outside any hot path.
class RealFft {
 public:
  /// @param n transform size (number of real samples), n >= 1. Throws std::invalid_argument
  ///          for n == 0, std::runtime_error if FFTW cannot plan.
  explicit RealFft(std::size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;
  RealFft(RealFft&& other) noexcept;
  RealFft& operator=(RealFft&& other) noexcept;

  /// Number of real samples N.
  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  /// Number of complex bins N/2 + 1.
  [[nodiscard]] std::size_t bins() const noexcept { return n_ / 2 + 1; }

  /// in: N reals; out: N/2+1 complex bins, unnormalised (see file comment). RT-safe.
  void forward(const double* in, std::complex<double>* out) noexcept;
  /// in: N/2+1 complex bins; out: N reals, scaled by 1/N so that it inverts forward(). RT-safe.
  void inverse(const std::complex<double>* in, double* out) noexcept;

  /// Allocating conveniences for off-line code. `in.size()` must equal size() (resp. bins()),
  /// otherwise std::invalid_argument.
  [[nodiscard]] std::vector<std::complex<double>> forward(const std::vector<double>& in);
  [[nodiscard]] std::vector<double> inverse(const std::vector<std::complex<double>>& in);

 private:
  void release() noexcept;

  std::size_t n_ = 0;
  double* real_ = nullptr;   // fftw_malloc'd, N
  void* complex_ = nullptr;  // fftw_complex*, N/2+1 (void* keeps fftw3.h out of this header)
  void* plan_r2c_ = nullptr;
  void* plan_c2r_ = nullptr;
};

/// Smallest n' >= n whose only prime factors are 2, 3 and 5 (FFTW is fastest on those).
[[nodiscard]] std::size_t next_fast_size(std::size_t n);

}  // namespace shakelab::signal

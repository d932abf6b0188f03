#pragma once
/// @file Drive calculation (paper Section 3.3) and the frequency-domain filtering it shares with
/// the classical method (Section 4.2): x -> FFT -> times H(f) -> IFFT. Plans are made once per
/// block length, off the real-time thread.
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include "engine/control/setpoint.hpp"
#include "engine/signal/fft.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::control {

/// How the block is convolved with the response.
enum class DriveConvolution {
  /// The paper as printed: one FFT over the block, multiply, IFFT — a circular convolution.
  /// The building's response tail at the end of the block wraps back to t = 0 (model.md: a
  /// constant force offset of about 300 N for the paper's reference).
  kCircular,
  /// Zero-padded to twice the block (next fast FFT size), so the product is a linear
  /// convolution and nothing wraps; the first N samples are kept (issue 8).
  kLinear,
};

/// Linear interpolation (real and imaginary parts) of a response given on an increasing grid
/// freq_hz onto the bins k * df_hz, k = 0..bins-1; zero outside [freq_hz.front(),
/// freq_hz.back()] and at DC. Throws std::invalid_argument if the sizes differ, the grid is
/// not increasing or df_hz <= 0.
[[nodiscard]] std::vector<std::complex<double>> interpolate_response(
    std::span<const double> freq_hz, std::span<const std::complex<double>> h, std::size_t bins,
    double df_hz);

/// y = IFFT(H * FFT(x)) over a block of a fixed number of samples, H interpolated once onto the
/// FFT grid. Construction and set_response() allocate (off-line); apply() does not.
class SpectralFilter {
 public:
  /// Throws std::invalid_argument for n_samples < 2 or dt_s <= 0.
  SpectralFilter(std::size_t n_samples, double dt_s, DriveConvolution convolution);
  /// H(f) given at freq_hz (Hz), e.g. an IdentificationResult's inv. Off-line.
  void set_response(std::span<const double> freq_hz, std::span<const std::complex<double>> h);
  /// in and out hold n_samples values each (they may be the same array). No allocation.
  void apply(const double* in, double* out) noexcept;
  /// Allocating convenience; in.size() must equal n_samples (std::invalid_argument).
  [[nodiscard]] std::vector<double> apply(std::span<const double> in);

  [[nodiscard]] std::size_t n_samples() const noexcept { return n_; }
  [[nodiscard]] std::size_t fft_size() const noexcept { return fft_.size(); }
  [[nodiscard]] double df_hz() const noexcept { return df_hz_; }
  /// H on the FFT grid (bins() values).
  [[nodiscard]] const std::vector<std::complex<double>>& response_on_grid() const noexcept {
    return h_;
  }

 private:
  std::size_t n_;
  double dt_s_;
  double df_hz_;
  signal::RealFft fft_;
  std::vector<std::complex<double>> h_;
  std::vector<std::complex<double>> spectrum_;
  std::vector<double> work_;
};

/// Section 3.3: desired pressure-force time derivative Aw dP_des/dt (N/s) for a reference
/// acceleration (m/s^2) sampled every dt_s, from the force IF (result.response.inv,
/// (N/s)/(m/s^2)).
[[nodiscard]] std::vector<double> fl_drive(std::span<const double> a_ref_m_s2, double dt_s,
                                           const sysid::FrequencyResponse& force_response,
                                           DriveConvolution convolution);

/// Per-cycle setpoints for an FL(+TVC) run: a_ref, the drift-free d_ref/v_ref, dp_des. All spans
/// must have the same length (std::invalid_argument otherwise).
[[nodiscard]] std::vector<Setpoint> make_fl_setpoints(std::span<const double> a_ref_m_s2,
                                                      std::span<const double> v_ref_m_s,
                                                      std::span<const double> d_ref_m,
                                                      std::span<const double> dp_des_n_s);

/// Per-cycle setpoints of a feed-forward (classical / open-loop) run: a_ref for the error
/// figures and u_ff. Same length rule.
[[nodiscard]] std::vector<Setpoint> make_feedforward_setpoints(std::span<const double> a_ref_m_s2,
                                                               std::span<const double> u_ff_v);

}  // namespace shakelab::control

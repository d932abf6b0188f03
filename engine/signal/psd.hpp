#pragma once
/// @file Welch power spectral density: the averaged periodogram of overlapping, windowed,
/// mean-removed segments (Welch 1967), one-sided, in units^2/Hz. Random-vibration acceptance
/// compares the PSD of the measured table acceleration with the reference's, line by line.
/// Off-line code (allocates, plans an FFT).
#include <cstddef>
#include <span>
#include <vector>

namespace shakelab::signal {

/// One-sided PSD on the lines k * df_hz, k = 0..segment/2.
struct Psd {
  std::vector<double> freq_hz;
  std::vector<double> density;  ///< units^2/Hz (m^2/s^4/Hz for an acceleration in m/s^2)
  double df_hz = 0.0;           ///< line spacing = 1 / (segment * dt_s)
  std::size_t segment = 0;      ///< samples per segment
  std::size_t segments = 0;     ///< number averaged
};

/// Welch estimate with a periodic Hann window and 50 % overlap. The segment length is
/// round(1 / (resolution_hz * dt_s)) samples, so the line spacing is resolution_hz (to the
/// rounding); a record shorter than one segment is refused. Each segment's mean is removed.
/// Scaling: density_k = c_k |X_k|^2 / (fs * sum w^2) with c_k = 2 on interior lines and 1 at
/// DC and Nyquist, so that sum_k density_k * df_hz equals the mean square of the windowed
/// signal (Parseval) and a white sequence of variance s^2 reads 2 s^2 / fs.
/// Throws std::invalid_argument for dt_s <= 0, resolution_hz <= 0 or a record too short.
[[nodiscard]] Psd welch_psd(std::span<const double> x, double dt_s, double resolution_hz);

}  // namespace shakelab::signal

#pragma once
/// @file Auto/cross spectra by linear averaging over blocks, and the FRF estimators H1, H2,
/// Hv with ordinary coherence (Bendat & Piersol; paper Section 3.2.1).
///
/// Convention: X, Y are the DFTs of one whole block of input x and output y (RealFft, no
/// window). Gxx = <|X|^2>, Gyy = <|Y|^2>, Gxy = <conj(X)*Y>, averaged linearly over blocks
/// (absolute scaling is irrelevant to the ratios and is not applied).
///
/// One rectangular-windowed FFT per whole block, no overlap: the identification excitation is
/// switched off for the second half of each block, so the response has died out by the block's
/// end; the block then holds the whole (linear) convolution, Y = H*X holds bin by bin with no
/// leakage, and any taper window would only throw away signal (the paper's leakage argument).
#include <complex>
#include <cstddef>
#include <vector>

#include "engine/signal/fft.hpp"

namespace shakelab::sysid {

/// Averaged spectra on bins k = 0..N/2 of blocks of N samples; bin k is at k*df_hz.
struct CrossSpectra {
  std::vector<double> gxx;
  std::vector<double> gyy;
  std::vector<std::complex<double>> gxy;  ///< <conj(X) Y>
  int blocks = 0;
  double df_hz = 0.0;
};

/// Accumulates spectra block by block (one FFT plan per block length, made in the ctor).
class SpectralAccumulator {
 public:
  /// Throws std::invalid_argument for block_len < 2 or dt_s <= 0.
  SpectralAccumulator(std::size_t block_len, double dt_s);
  /// Adds one block: x and y each hold block_len() samples. Allocation-free.
  void add_block(const double* x, const double* y) noexcept;
  /// Adds one block given by its spectra (block_len()/2 + 1 bins of RealFft::forward of x and
  /// of y): add_block() without the transforms, for callers that take them on other threads
  /// or share one transform between two accumulators. Same sums, bit for bit. Allocation-free.
  void add_spectra(const std::complex<double>* x, const std::complex<double>* y) noexcept;
  /// Number of bins, block_len()/2 + 1.
  [[nodiscard]] std::size_t bins() const noexcept { return sxx_.size(); }
  [[nodiscard]] std::size_t block_len() const noexcept { return n_; }
  /// The linear averages so far (throws std::logic_error if no block was added).
  [[nodiscard]] CrossSpectra result() const;

 private:
  std::size_t n_;
  double dt_s_;
  signal::RealFft fft_;
  std::vector<std::complex<double>> x_, y_;
  std::vector<double> sxx_, syy_;
  std::vector<std::complex<double>> sxy_;
  int blocks_ = 0;
};

/// H1 = Gxy/Gxx: unbiased by output noise; biased LOW by uncorrelated input noise of spectrum
/// Nxx: E[H1] = H / (1 + Nxx/Sxx).
[[nodiscard]] std::vector<std::complex<double>> h1(const CrossSpectra& s);

/// H2 = Gyy/Gyx with Gyx = conj(Gxy): unbiased by input noise; biased HIGH by output noise
/// Nyy: E[H2] = H * (1 + Nyy/(|H|^2 Sxx)).
[[nodiscard]] std::vector<std::complex<double>> h2(const CrossSpectra& s);

/// Hv, the total-least-squares estimate on the 2x2 spectral matrix [[Gxx, Gxy],[Gyx, Gyy]]
/// after scaling y by 1/sqrt(kappa), kappa = Nyy/Nxx (ratio of the output and input noise
/// spectra; 1 = unscaled):
///   Hv = (Gyy - kappa*Gxx + sqrt((Gyy - kappa*Gxx)^2 + 4*kappa*|Gxy|^2)) / (2*Gyx).
/// With the true kappa it is consistent under noise on both sides; it always lies between H1
/// and H2 in magnitude (|H1| <= |Hv| <= |H2|), with the same phase as H1.
[[nodiscard]] std::vector<std::complex<double>> hv(const CrossSpectra& s, double kappa = 1.0);

/// Ordinary coherence |Gxy|^2 / (Gxx*Gyy), 0 where either autospectrum is zero.
[[nodiscard]] std::vector<double> coherence(const CrossSpectra& s);

}  // namespace shakelab::sysid

#pragma once
/// @file Reference and excitation waveforms: band-limited gaussian random, sine sweeps, and
/// recorded accelerograms resampled to the control period. Off-line code (allocates).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/signal/window.hpp"

namespace shakelab::signal {

/// How the random spectrum is drawn inside the band.
enum class SpectrumKind {
  kRandomPhase,  ///< flat amplitude, uniform random phase: exactly flat spectrum, gaussian
                 ///< amplitude distribution in time by the central limit theorem
  kGaussian,     ///< independent gaussian real/imag parts: a sample of a flat-PSD gaussian process
};

/// How a reference is scaled after windowing.
enum class ScaleKind { kPeak, kRms };

/// A band-limited random acceleration reference (paper Section 4.1: 1-80 Hz, 20 s, Hann,
/// 25 m/s^2 peak).
struct RandomReferenceSpec {
  double band_lo_hz = 1.0;
  double band_hi_hz = 80.0;
  double duration_s = 20.0;
  double dt_s = 1e-4;
  std::uint64_t seed = 1;
  WindowSpec window{};  ///< Hann by default
  SpectrumKind spectrum = SpectrumKind::kRandomPhase;
  ScaleKind scale = ScaleKind::kPeak;
  double target = 25.0;  ///< peak |a| (kPeak) or rms (kRms) after windowing, in signal units
};

/// Zero-mean random signal of n samples at dt_s whose DFT is non-zero exactly on the bins
/// band_lo_hz <= k/(n*dt_s) <= band_hi_hz (and zero at DC and elsewhere); unit rms. Built in
/// the frequency domain then inverse-FFT'd. Throws std::invalid_argument for n < 2, dt <= 0,
/// 0 <= lo < hi violated, or a band holding no bin.
[[nodiscard]] std::vector<double> band_limited_random(
    std::size_t n, double dt_s, double band_lo_hz, double band_hi_hz, std::uint64_t seed,
    SpectrumKind kind = SpectrumKind::kRandomPhase);

/// Random reference: band_limited_random over round(duration/dt) samples, multiplied by the
/// window, scaled so that the peak (or rms) equals spec.target exactly. Deterministic in seed.
/// Throws std::invalid_argument on bad spec (non-positive duration/target, bad band...).
[[nodiscard]] std::vector<double> random_reference(const RandomReferenceSpec& spec);

/// Positional form of random_reference (peak scaling).
[[nodiscard]] std::vector<double> random_reference(double band_lo_hz, double band_hi_hz,
                                                   double duration_s, double dt_s,
                                                   std::uint64_t seed, WindowSpec window,
                                                   double peak);

enum class SweepKind {
  kLogarithmic,  ///< f(t) = f0*(f1/f0)^(t/T): equal time per octave
  kLinear,       ///< f(t) = f0 + (f1-f0)*t/T
};

/// Sine sweep a(t) = amplitude * w(t) * sin(phi(t)), phi(0) = 0, instantaneous frequency from
/// f0 to f1 over duration_s, sampled at dt_s (round(duration/dt)+1 samples, t = 0..T).
/// w is a raised-cosine taper of taper_s at each end (0 disables it) so the record starts and
/// ends at rest without a step. Throws std::invalid_argument for f0 <= 0, f1 <= 0, f1 beyond
/// Nyquist, duration <= 0, 2*taper_s > duration.
[[nodiscard]] std::vector<double> sine_sweep(double f0_hz, double f1_hz, double duration_s,
                                             double amplitude, double dt_s,
                                             SweepKind kind = SweepKind::kLogarithmic,
                                             double taper_s = 0.5);

enum class ResampleMethod {
  kBandLimited,  ///< FFT (trigonometric) interpolation, anti-aliased when downsampling
  kCubic,        ///< Catmull-Rom cubic (local, C1; exact on quadratics)
};

/// Resamples a record sampled at dt_in_s onto the grid t = m*dt_out_s, m = 0.. while
/// t <= (n-1)*dt_in_s.
///  - kBandLimited: the line joining the first and last samples is removed (so the periodic
///    extension FFT interpolation assumes has no jump), the spectrum is zero-padded (or, when
///    downsampling, truncated: bins above the new Nyquist are dropped = ideal anti-alias
///    filter) to L = round(n*dt_in/dt_out) samples, inverse-FFT'd, then the few-ppm mismatch
///    between n*dt_in/L and dt_out is taken up by Catmull-Rom interpolation on that densely
///    sampled result; the line is added back.
///  - kCubic: Catmull-Rom directly on the input (no anti-aliasing: use for upsampling only).
/// Throws std::invalid_argument for fewer than 2 samples or non-positive steps.
[[nodiscard]] std::vector<double> resample_record(
    const std::vector<double>& samples, double dt_in_s, double dt_out_s,
    ResampleMethod method = ResampleMethod::kBandLimited);

}  // namespace shakelab::signal

#pragma once
/// @file Acceptance of a seismic or random-vibration test beyond the RMS error: the test
/// response spectrum (TRS, of the measured table acceleration) against the required one (RRS:
/// the reference's own, or a given shape) within a tolerance band (IEEE 693, ICC-ES AC156),
/// and the Welch PSD of the measured acceleration against the reference's within +/- a
/// number of dB per line. Pure functions of recorded histories. Off-line (allocates).
#include <optional>
#include <span>
#include <vector>

namespace shakelab::jobs {

struct ResponseSpectrumCriterion {
  double damping_ratio = 0.05;
  double band_lo_hz = 1.0;
  double band_hi_hz = 33.0;
  double lower_tolerance = -0.10;  ///< TRS/RRS - 1 may not go below this
  double upper_tolerance = 0.30;   ///< nor above this
  std::size_t points = 60;         ///< log-spaced lines over the band
  /// A required spectrum shape (pseudo-acceleration, m/s^2) at increasing frequencies covering
  /// the band, interpolated log-log; empty = the reference's own spectrum.
  std::vector<double> required_freq_hz;
  std::vector<double> required_accel_m_s2;
  bool operator==(const ResponseSpectrumCriterion&) const = default;
};

struct ResponseSpectrumResult {
  std::vector<double> freq_hz;
  std::vector<double> required;  ///< RRS, m/s^2
  std::vector<double> achieved;  ///< TRS, m/s^2
  double ratio_min = 0.0;        ///< min TRS/RRS over the band
  double ratio_max = 0.0;
  bool passed = false;
};

/// TRS of `measured` against the RRS (of `reference` or the given shape). Both histories at
/// dt_s are first resampled (band-limited) to a step of at most 1/(20 band_hi) so the
/// recursion's piecewise-linear input is exact enough. Throws std::invalid_argument on bad
/// criteria (band not increasing, a shape that does not cover the band).
[[nodiscard]] ResponseSpectrumResult check_response_spectrum(std::span<const double> measured,
                                                             std::span<const double> reference,
                                                             double dt_s,
                                                             const ResponseSpectrumCriterion& c);

struct PsdCriterion {
  double band_lo_hz = 1.0;
  double band_hi_hz = 80.0;
  double tolerance_db = 3.0;
  double resolution_hz = 0.5;
  bool operator==(const PsdCriterion&) const = default;
};

struct PsdResult {
  std::vector<double> freq_hz;    ///< lines in the band
  std::vector<double> reference;  ///< (m/s^2)^2/Hz
  std::vector<double> measured;
  double worst_db = 0.0;  ///< 10 log10(measured/reference) of largest magnitude
  double worst_freq_hz = 0.0;
  bool passed = false;
};

/// Welch PSDs (signal::welch_psd) of both histories, compared line by line over the band.
/// Throws std::invalid_argument as welch_psd does, or for a band without a line.
[[nodiscard]] PsdResult check_psd(std::span<const double> measured,
                                  std::span<const double> reference, double dt_s,
                                  const PsdCriterion& c);

}  // namespace shakelab::jobs

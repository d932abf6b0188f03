#pragma once
/// @file Drift-free integration of acceleration records and the figures of a reference.
/// Off-line (allocates, plans FFTs).
#include <vector>

namespace shakelab::signal {

struct IntegratedMotion {
  std::vector<double> velocity;      ///< m/s (for an acceleration input in m/s^2)
  std::vector<double> displacement;  ///< m
};

/// Band-limited integration in the frequency domain: the record is zero-padded to at least
/// twice its length (next 2-3-5 size) so that the non-causal tails of the band-limited
/// integrator fall into the padding instead of wrapping from the end of the record onto its
/// start; then V = A/(j w) and D = A/(j w)^2 on bins with band_lo_hz <= f <= band_hi_hz, zero
/// outside the band and at DC (so there is no constant or linear drift); inverse FFT and
/// truncation to the original length. For a record whose content lies inside the band and that
/// starts and ends at rest this is the exact integral up to the padding's leakage.
/// Throws std::invalid_argument for an empty record, dt <= 0 or a bad band.
[[nodiscard]] IntegratedMotion integrate_band_limited(const std::vector<double>& accel, double dt_s,
                                                      double band_lo_hz, double band_hi_hz);

/// Peak figures of an acceleration reference (paper Section 4.1: ~30 mm, 0.4 m/s, 25 m/s^2).
struct ReferenceStats {
  double peak_displacement_m = 0.0;
  double peak_velocity_m_s = 0.0;
  double peak_accel_m_s2 = 0.0;
  double rms_accel_m_s2 = 0.0;
};

/// Peaks of the reference and of its band-limited integrals (integrate_band_limited).
[[nodiscard]] ReferenceStats reference_stats(const std::vector<double>& accel, double dt_s,
                                             double band_lo_hz, double band_hi_hz);

}  // namespace shakelab::signal

#pragma once
/// @file Elastic response spectra of acceleration histories: the peak response of a damped
/// single-degree-of-freedom oscillator on the moving base, for each natural frequency of a
/// grid. Seismic qualification (IEEE 693, ICC-ES AC156) compares the test response spectrum
/// (TRS, of the measured table acceleration) with the required one (RRS) on such a grid.
/// Off-line code (allocates).
#include <cstddef>
#include <span>
#include <vector>

namespace shakelab::signal {

/// Exact one-step recursion of the relative displacement u and velocity v of
///   u'' + 2*zeta*w*u' + w^2*u = -a_g(t)
/// for a base acceleration a_g that is linear between samples (Nigam & Jennings 1969): the
/// state after one step is a linear function of the state before and of the two samples,
///   [u1, v1] = A [u0, v0] + B [a0, a1],
/// with A, B evaluated from the closed-form solution of the ODE over the step. No
/// approximation beyond the piecewise-linear input, so any step size is stable.
struct SdofRecursion {
  double a11 = 0, a12 = 0, a21 = 0, a22 = 0;
  double b11 = 0, b12 = 0, b21 = 0, b22 = 0;
  /// @param freq_hz natural frequency (> 0), @param zeta damping ratio in [0, 1),
  /// @param dt_s sample step (> 0). Throws std::invalid_argument otherwise.
  SdofRecursion(double freq_hz, double zeta, double dt_s);
};

/// Peaks of one oscillator's response over a record (from rest).
struct SdofPeaks {
  double displacement_m = 0.0;     ///< max |u|, relative displacement
  double velocity_m_s = 0.0;       ///< max |u'|, relative velocity
  double absolute_accel_m_s2 = 0;  ///< max |u'' + a_g| = max |2 zeta w u' + w^2 u|
  double pseudo_accel_m_s2 = 0.0;  ///< w^2 * max |u| (PSA)
};

/// Response of one oscillator to accel (m/s^2) sampled every dt_s, starting from rest. After
/// the record, `free_tail_s` seconds of free vibration are also scanned (a long-period
/// oscillator may peak after the shaking ends). Throws std::invalid_argument as SdofRecursion.
[[nodiscard]] SdofPeaks sdof_peaks(std::span<const double> accel, double dt_s, double freq_hz,
                                   double zeta, double free_tail_s = 0.0);

/// `points` frequencies spaced evenly in log between f_lo_hz and f_hi_hz inclusive
/// (0 < f_lo < f_hi, points >= 2; std::invalid_argument otherwise).
[[nodiscard]] std::vector<double> log_frequency_grid(double f_lo_hz, double f_hi_hz,
                                                     std::size_t points);

/// Pseudo-acceleration response spectrum (m/s^2) of accel on the given frequencies, damping
/// zeta, with a free-vibration tail of 1.5 periods of the lowest frequency so that late peaks
/// are not missed. For a record sampled coarsely against the highest frequency (dt_s > 1/(10
/// f)), resample it first: the recursion is exact for piecewise-linear input, which is itself
/// an approximation of a band-limited record.
[[nodiscard]] std::vector<double> pseudo_accel_spectrum(std::span<const double> accel, double dt_s,
                                                        std::span<const double> freq_hz,
                                                        double zeta);

}  // namespace shakelab::signal

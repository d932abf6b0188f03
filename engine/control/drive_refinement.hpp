#pragma once
/// @file Pre-test drive iteration for FL(+TVC) runs: after a low-level run, the pressure-force
/// derivative drive is corrected per frequency from the measured tracking error, and the next
/// run (at a higher level) plays the corrected drive. Commercial controllers call this on-line
/// or pre-test iteration; it is the classical update of Section 4.2 applied to the FL drive,
/// with three refinements:
///  - the correction inverts the closed loop, not the open one: with the TVC on, a drive change
///    dD moves the acceleration by S(f) FRF(f) dD, where S = 1/(1 + L) is the TVC loop's
///    sensitivity (L from the identified FRF and the gains, see tvc_loop_gain), so
///    dD = k IF(f) E(f) / S(f). Without that factor the update would be slowed by S (|S| ~
///    1/200 at 1 Hz) exactly where the TVC already hides the drive's error;
///  - the error of a run at level g is divided by g (the plant is linear to the extent FL
///    makes it so), the correction is relaxed by k, and it is weighted by the coherence
///    between the played reference and the measured acceleration (gamma^2, Welch-averaged),
///    so that lines where the accelerometer noise dominates are left alone;
///  - the correction is confined to a band (the reference's) and zero outside it.
/// Off-line code (allocates, plans FFTs).
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include "engine/control/controller_config.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::control {

/// The TVC loop gain of the improved variant as the controller sees it, from the identified
/// force FRF (a per Aw dP/dt) and the valve's force-rate gain at mid-stroke:
///   L(jw) = C_sp F1 FRF(jw) (Ka + Kv/(jw) + Kd/(jw)^2) e^{-1.5 jw dt},
/// F1 = 2 beta Aw g sqrt((Ps - PR)/2) / v0 (Eq 11 at rest, mid-stroke). With a TVC off (all
/// gains zero) L = 0.
struct LoopModel {
  double spool_gain_m_v = 1.8e-4;          ///< C_sp (identified)
  double force_rate_gain_n_s_m = 1.48e11;  ///< F1 at mid-stroke, (N/s) per metre of spool
  TvcGains gains{};
  double dt_s = 1e-4;
  /// From an identification's hydraulic estimate and the known plant quantities.
  static LoopModel from(const sysid::HydraulicEstimate& h, double chamber_volume_m3,
                        double supply_pressure_pa, double return_pressure_pa, TvcGains gains,
                        double dt_s);
};

/// L(jw) at the frequencies of `frf` (force FRF, (m/s^2)/(N/s)).
[[nodiscard]] std::vector<std::complex<double>> tvc_loop_gain(const sysid::FrequencyResponse& frf,
                                                              const LoopModel& m);

struct RefinementOptions {
  double relaxation = 0.7;  ///< k in (0, 1]
  double band_lo_hz = 0.1;  ///< correction band
  double band_hi_hz = 50.0;
  double coherence_segment_s = 4.0;  ///< Welch segment of the coherence weighting
  double min_coherence = 0.2;        ///< below this the line is not corrected at all
  /// rms per sample of the measurement noise in (played - measured), e.g. the accelerometer's
  /// noise floor; > 0 adds a Wiener weight max(0, 1 - N/<|E|^2>) per line, with N the noise's
  /// expected power on a line (n sigma^2 / level^2) and <|E|^2> the error's power averaged over
  /// +/- smoothing_hz. A pre-run at level g sees that noise 1/g larger against its error, and
  /// correcting it would replay that run's noise, 1/g larger, at full level.
  double noise_rms_m_s2 = 0.0;
  double smoothing_hz = 0.5;
};

/// What one refinement step did, for the run's record.
struct RefinementReport {
  double error_rms_m_s2 = 0.0;       ///< of the measured error, scaled to unit level
  double correction_rms_n_s = 0.0;   ///< rms of the drive change
  double mean_weight_in_band = 0.0;  ///< mean coherence weight over the band's lines
};

/// One update. All histories at dt_s, same length n (the tracking part of the run):
///  - drive_n_s: the drive Aw dP_des/dt the run played, at unit level (before its level);
///  - played_ref_m_s2: the reference as the loop gave it (level, fades), i.e. the recording's
///    aref; measured_m_s2: the measured acceleration; level: the run's level scale (> 0);
///  - frf: the identified force FRF; loop: the TVC loop model (gains zero for plain FL).
/// Returns the corrected drive at unit level. Linear convolution (zero-padded to twice n).
/// Throws std::invalid_argument on mismatched lengths, level <= 0 or bad options.
[[nodiscard]] std::vector<double> refine_drive(std::span<const double> drive_n_s,
                                               std::span<const double> played_ref_m_s2,
                                               std::span<const double> measured_m_s2, double level,
                                               double dt_s, const sysid::FrequencyResponse& frf,
                                               const LoopModel& loop,
                                               const RefinementOptions& options,
                                               RefinementReport* report = nullptr);

/// Magnitude-squared coherence of x and y by Welch averaging (Hann, 50 % overlap, segments of
/// segment samples), interpolated onto the bins k / (nfft dt), k = 0..nfft/2. Lines with no
/// power read 0.
[[nodiscard]] std::vector<double> coherence_on_grid(std::span<const double> x,
                                                    std::span<const double> y, std::size_t segment,
                                                    std::size_t nfft);

}  // namespace shakelab::control

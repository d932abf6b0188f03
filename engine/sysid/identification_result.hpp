#pragma once
/// @file The value objects an identification produces (paper Section 3.2). Storage archives
/// them, the API serves them, the controller consumes them.
#include <complex>
#include <string>
#include <vector>

namespace shakelab::sysid {

/// kAuto (issue 19): Hv when the measured noise floor of the input (force) channel would bias
/// H1 by more than IdentificationSettings::auto_h1_bias_threshold in some band, H1 otherwise.
enum class Estimator { kH1, kH2, kHv, kAuto };

/// The identification drive's spectrum (issue 19).
enum class ExcitationKind {
  /// The paper's: flat amplitude over the band, peak |u| = amplitude_v.
  kFlat,
  /// The flat drive's spectrum times |1 + j f/shaped_corner_hz| (the servovalve spool's
  /// first-order corner): flat below the corner, rising above it, so the spool stroke (the
  /// flow, hence the force and acceleration) stays flat up to band_hi_hz instead of rolling off
  /// where the IF matters most (40-80 Hz). Below the corner, where the drive's stroke comes
  /// from, it is the flat drive bin for bin; the peak voltage rises.
  kShaped,
};

/// How an identification is excited and processed (Section 3.2.1). SI units.
struct IdentificationSettings {
  int blocks = 16;
  double block_duration_s = 20.0;
  double band_lo_hz = 0.1;
  double band_hi_hz = 100.0;
  /// Peak |u| of the flat gaussian excitation; a shaped one is the flat one's spectrum
  /// amplified above the corner (its peak is then higher, see the record's excitation figures).
  double amplitude_v = 0.02;
  double duty_cycle = 0.5;  ///< fraction of each block that is excited
  Estimator estimator = Estimator::kAuto;
  unsigned long long seed = 1;  ///< excitation seed
  /// IF inversion: below this coherence a bin is treated as unreliable (see if_inversion).
  double coherence_floor = 0.5;
  /// Flat by default: measured over seeds 1-5 (paper reference, noise on, auto estimator) the
  /// shaped drive cuts the IF scatter at 40-80 Hz (0.9-1.7 % against 3.0-8.0 %) and the run
  /// error from 0.0130 to 0.0123 m/s^2 (corner 15.9 or 30 Hz), but shakes the specimen's first
  /// storey up to twice as hard (0.83 against 0.43 m/s^2 peak; README, issue 19).
  ExcitationKind excitation = ExcitationKind::kFlat;
  /// kShaped: corner of the rise, Hz; the spool's 1/(2 pi tau_sp) from the valve's data sheet
  /// (tau_sp = 10 ms: 15.9 Hz). The identification itself does not know tau_sp yet.
  double shaped_corner_hz = 15.9;
  /// Sensors recorded at rest (valve at null) before the excitation: the noise floor per
  /// channel and per band. 0 skips it (kAuto then reads the noise the sensor chain declares).
  double rest_duration_s = 2.0;
  /// kAuto: Hv when the input noise would bias |H1| low by more than this fraction in some band
  /// (E[H1] = H / (1 + Nxx/Sxx)).
  double auto_h1_bias_threshold = 0.01;
};

/// What the sensors read at rest before the excitation (valve at null): rms about the line
/// through the record (a table at rest may creep), per channel, in the channel's unit.
struct NoiseFloor {
  bool measured = false;  ///< false: no rest record (figures below are 0)
  double duration_s = 0.0;
  double accel_rms_m_s2 = 0.0;
  double displacement_rms_m = 0.0;
  double p1_rms_pa = 0.0;
  double p2_rms_pa = 0.0;
  double spool_rms_m = 0.0;
  double force_rms_n = 0.0;  ///< Aw (P1 - P2), the FRF's input
};

/// Per band of the identification: how far the recorded signals stand above the noise floor.
struct BandQuality {
  double lo_hz = 0.0;
  double hi_hz = 0.0;
  /// 10 log10 of signal power over noise power in the band (signal = recorded - noise floor),
  /// force and acceleration; 200 dB stands for "no measurable noise".
  double force_snr_db = 0.0;
  double accel_snr_db = 0.0;
  /// Nxx/Sxx in the band: how much H1 underestimates |AF| there (0 without a noise floor).
  double h1_bias = 0.0;
  double mean_coherence = 0.0;
  double excitation_rms_v = 0.0;  ///< rms of the drive's content in the band (excited part)
};

/// Hydraulic parameters of the linearized servoactuator (Eq 23), as the FL scheme needs them.
struct HydraulicEstimate {
  double area_m2 = 0.0;                ///< Aw
  double bulk_modulus_pa = 0.0;        ///< beta (v0 given)
  double flow_gain = 0.0;              ///< g = Cd*K_sp*sqrt(2/rho), per metre of spool
  double rod_damping_ns_m = 0.0;       ///< Cp
  double rod_mass_kg = 0.0;            ///< mp
  double spool_gain_m_v = 0.0;         ///< C_sp
  double spool_time_constant_s = 0.0;  ///< tau_sp
  double fit_residual_rel = 0.0;       ///< worst relative residual of the three regressions
  double condition_number = 0.0;       ///< worst condition number of the regressions
};

/// Frequency-domain result: AF = a/F, FRF = a/(dF/dt) = AF/(j w), IF = 1/FRF (band-limited).
struct FrequencyResponse {
  std::vector<double> freq_hz;
  std::vector<std::complex<double>> af;   ///< (m/s^2)/N
  std::vector<std::complex<double>> frf;  ///< (m/s^2)/(N/s)
  std::vector<std::complex<double>> inv;  ///< IF, (N/s)/(m/s^2); zero outside the band
  std::vector<double> coherence;          ///< ordinary coherence F -> a, 0..1
  double df_hz() const { return freq_hz.size() > 1 ? freq_hz[1] - freq_hz[0] : 0.0; }
};

struct IdentificationQuality {
  double min_coherence_in_band = 0.0;
  double mean_coherence_in_band = 0.0;
  double band_lo_hz = 0.0;  ///< band the quality figures refer to
  double band_hi_hz = 0.0;
  int low_coherence_bins = 0;  ///< bins in band below the coherence floor
  // Issue 19: noise floor, estimator choice and excitation figures.
  Estimator estimator_used = Estimator::kH1;  ///< never kAuto
  std::string estimator_reason;               ///< why, in words, with the numbers
  /// Noise ratio Nyy/Nxx the Hv estimate used ((m/s^2)^2/N^2), 0 for H1/H2.
  double hv_kappa = 0.0;
  NoiseFloor noise_floor;
  std::vector<BandQuality> bands;
  ExcitationKind excitation = ExcitationKind::kFlat;
  double excitation_peak_v = 0.0;  ///< largest |u| of the drive
  double excitation_rms_v = 0.0;   ///< rms over the excited part of the blocks
};

struct IdentificationResult {
  IdentificationSettings settings;
  FrequencyResponse response;  ///< force -> acceleration, the FL method's model
  /// Voltage -> acceleration (H1), the classical method's model: af and frf both hold a/u in
  /// (m/s^2)/V, inv holds u/a.
  FrequencyResponse voltage_response;
  HydraulicEstimate hydraulics;
  IdentificationQuality quality;
};

}  // namespace shakelab::sysid

#pragma once
/// @file The value objects an identification produces (paper Section 3.2). Storage archives
/// them, the API serves them, the controller consumes them.
#include <complex>
#include <vector>

namespace shakelab::sysid {

enum class Estimator { kH1, kH2, kHv };

/// How an identification is excited and processed (Section 3.2.1). SI units.
struct IdentificationSettings {
  int blocks = 16;
  double block_duration_s = 20.0;
  double band_lo_hz = 0.1;
  double band_hi_hz = 100.0;
  double amplitude_v = 0.02;   ///< peak |u| of the gaussian excitation
  double duty_cycle = 0.5;     ///< fraction of each block that is excited
  Estimator estimator = Estimator::kH1;
  unsigned long long seed = 1; ///< excitation seed
  /// IF inversion: below this coherence a bin is treated as unreliable (see if_inversion).
  double coherence_floor = 0.5;
};

/// Hydraulic parameters of the linearized servoactuator (Eq 23), as the FL scheme needs them.
struct HydraulicEstimate {
  double area_m2 = 0.0;              ///< Aw
  double bulk_modulus_pa = 0.0;      ///< beta (v0 given)
  double flow_gain = 0.0;            ///< g = Cd*K_sp*sqrt(2/rho), per metre of spool
  double rod_damping_ns_m = 0.0;     ///< Cp
  double rod_mass_kg = 0.0;          ///< mp
  double spool_gain_m_v = 0.0;       ///< C_sp
  double spool_time_constant_s = 0.0;///< tau_sp
  double fit_residual_rel = 0.0;     ///< worst relative residual of the three regressions
  double condition_number = 0.0;     ///< worst condition number of the regressions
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
  double band_lo_hz = 0.0;   ///< band the quality figures refer to
  double band_hi_hz = 0.0;
  int low_coherence_bins = 0;///< bins in band below the coherence floor
};

struct IdentificationResult {
  IdentificationSettings settings;
  FrequencyResponse response;      ///< force -> acceleration, the FL method's model
  /// Voltage -> acceleration (H1), the classical method's model: af and frf both hold a/u in
  /// (m/s^2)/V, inv holds u/a.
  FrequencyResponse voltage_response;
  HydraulicEstimate hydraulics;
  IdentificationQuality quality;
};

}  // namespace shakelab::sysid

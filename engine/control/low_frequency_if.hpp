#pragma once
/// @file The force impedance below the band a noisy identification can resolve. With sensor
/// noise the 20 mV identification excitation leaves the coherence at 0.01-0.3 below 1 Hz
/// (measured: 0.02 at 0.2 Hz, 0.36 at 0.5 Hz), so there the identified IF is shrunk towards
/// zero (sysid's coherence floor) and the FRF scatters by tens of percent. Yet well below the
/// specimen's first mode the physics is simple: table and specimen move together, and the
/// impedance from pressure-force rate to acceleration is that of a mass with viscous losses,
///   IF(jw) = dF/dt / a = C + jw (M0 - M2 w^2),
/// (C the rod and rail damping, M0 the whole moving mass, M2 the first term of the specimen's
/// dynamic amplification below its modes). The three numbers are fitted by coherence-weighted
/// least squares where the identification is good, and the model replaces the identified IF
/// below that band. Off-line (allocates).
#include "engine/sysid/identification_result.hpp"

namespace shakelab::control {

struct LowFrequencyModel {
  double damping_ns_m = 0.0;   ///< C
  double mass_kg = 0.0;        ///< M0
  double mass_w2_kg_s2 = 0.0;  ///< M2
  [[nodiscard]] std::complex<double> impedance(double freq_hz) const;
};

struct LowFrequencyOptions {
  double fit_lo_hz = 0.5;  ///< fit band (weights gamma^2 / (1 - gamma^2) favour good lines)
  double fit_hi_hz = 3.0;  ///< well below the first mode (6.2 Hz fixed-base for Table 1)
  /// Below blend_lo_hz the model alone, above blend_hi_hz the identification alone, a cosine
  /// crossfade in log frequency between.
  double blend_lo_hz = 1.0;
  double blend_hi_hz = 3.0;
};

/// Fits the model. Throws std::invalid_argument when the fit band holds fewer than 3 lines of
/// the response or the options are not increasing.
[[nodiscard]] LowFrequencyModel fit_low_frequency(const sysid::FrequencyResponse& r,
                                                  const LowFrequencyOptions& o = {});

/// A copy of r whose inv and frf (= 1/inv) follow the model below the blend band, crossfade
/// inside it, and keep the identification above; the model also fills the lines below the
/// identification band (0.1 Hz), all but DC.
[[nodiscard]] sysid::FrequencyResponse extend_low_frequency(const sysid::FrequencyResponse& r,
                                                            const LowFrequencyOptions& o = {});

}  // namespace shakelab::control

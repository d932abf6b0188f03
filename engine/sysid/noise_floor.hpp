#pragma once
/// @file The noise floor of an identification (issue 19): the sensors recorded at rest before
/// the excitation, as rms per channel and as noise spectra on the identification's FFT bins,
/// so the estimator can be chosen (H1 or Hv), Hv's noise ratio measured rather than assumed,
/// and the signal-to-noise ratio reported per band. Off-line (allocates, plans FFTs).
#include <cstddef>
#include <vector>

#include "engine/plant/plant_params.hpp"
#include "engine/sysid/identification_record.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::sysid {

/// Rms per channel of a rest record, each about its least-squares line (a table at rest
/// creeps slowly under valve noise; that is not sensor noise). `area_m2` makes the force
/// channel Aw (P1 - P2). An empty record gives measured = false.
[[nodiscard]] NoiseFloor measure_noise_floor(const IdentificationRecord::Rest& rest, double dt_s,
                                             double area_m2);

/// Noise spectra of the FRF's input (force) and output (acceleration) on bins k = 0..bins-1 of
/// a block of block_len samples, in the units SpectralAccumulator averages (E|X_k|^2 of the
/// unnormalised DFT of one block: N sigma^2 for white noise of variance sigma^2).
struct NoiseSpectra {
  std::vector<double> force;
  std::vector<double> accel;
  bool measured = false;  ///< from a rest record (true) or from the declared sensor chain
  /// Hv's noise ratio Nyy/Nxx, (m/s^2)^2/N^2, from the rest record above ratio_from_hz (see
  /// rest_noise_spectra); 0 when not measured.
  double sensor_ratio = 0.0;
};

/// Welch estimate (Hann segments of a quarter of the record, at most 0.5 s, half overlap,
/// each detrended) of the rest record's force and acceleration noise, interpolated onto the
/// block's bins. Throws std::invalid_argument for a rest record shorter than 64 samples.
///
/// With ratio_from_hz > 0 it also measures sensor_ratio, the ratio of the acceleration's to the
/// force's noise power from ratio_from_hz to 0.8 x Nyquist. A table "at rest" is not still: the
/// valve's own input noise moves it, and that motion is real (the force makes the
/// acceleration), so in the band it excites it is not measurement noise and would make Hv's
/// ratio too large (seed 1: 1.13e-7 in 0.1-100 Hz against the 8.64e-8 the sensors declare).
/// Far above the spool's corner and the oil column the motion has died out and only the
/// sensors' own noise is left; a ratio needs no absolute level, so anti-aliasing filters that
/// are the same on every channel cancel in it.
[[nodiscard]] NoiseSpectra rest_noise_spectra(const IdentificationRecord::Rest& rest, double dt_s,
                                              double area_m2, std::size_t block_len,
                                              std::size_t bins, double ratio_from_hz = 0.0);

/// White noise the sensor chain declares: noise_rms_v times the pressure gain on P1 and P2
/// (independent, so the force gets Aw sqrt(2) g_press noise_rms_v) and times the accelerometer
/// gain on a.
[[nodiscard]] NoiseSpectra declared_noise_spectra(const plant::SensorParams& sensors,
                                                  double area_m2, std::size_t block_len,
                                                  std::size_t bins);

}  // namespace shakelab::sysid

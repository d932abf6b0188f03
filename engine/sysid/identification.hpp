#pragma once
/// @file Identification (paper Section 3.2): play the excitation on a plant, record, and
/// post-process the record into an IdentificationResult. Off-line (allocates, plans FFTs);
/// the server records with the RT loop into an IdentificationRecord and calls
/// identify_from_record() on a worker thread.
///
/// Post-processing, in order:
///  1. hydraulic parameters by least squares on Eq 23 (hydraulic_ls.hpp);
///  2. force F = Aw_id * (P1m - P2m) from the measured pressures, with the Aw just identified
///     (the paper's Aw; the FL scheme imposes Aw_id * dP_des, so using the same Aw keeps the IF
///     and the FL consistent even if Aw_id is off);
///  3. spectra F -> a averaged linearly over the blocks (spectral.hpp: one rectangular FFT per
///     block, the excitation dies out in the second half), AF by settings.estimator; for kHv the
///     noise ratio kappa = Nyy/Nxx is taken from the known sensor chain: the same electrical
///     noise on every channel gives Nyy/Nxx = g_acc^2 / (2 Aw^2 g_press^2);
///  4. FRF = AF/(j w); IF = 1/FRF, regularised as follows (IF treatment):
///       - zero outside [band_lo_hz, band_hi_hz] and at DC: nothing was excited there, and the
///         drive must not inject what was never identified;
///       - inside the band, where the coherence gamma^2 >= coherence_floor, the plain inverse;
///       - where gamma^2 < coherence_floor, the inverse shrunk by gamma^2/coherence_floor
///         (continuous at the floor, -> 0 as the estimate becomes pure noise). Low coherence
///         means the AF estimate there is mostly noise, and a noisy |AF| that happens to be
///         small would make 1/AF blow up the drive; shrinking towards zero is the conservative
///         (Tikhonov-like) choice, and the TVC/iteration correct what remains.
///  5. voltage -> acceleration by H1 (the command is known exactly, so H1 is unbiased), its
///     inverse with the same treatment on the u -> a coherence (the classical method's model);
///  6. quality figures over the band.
/// Stored bins: k = 0 .. ceil(1.25 * band_hi_hz / df) (capped at Nyquist), df = 1/block
/// duration; beyond that the responses are not kept (IF is zero there anyway).
#include <complex>
#include <vector>

#include "engine/io/plant.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/sysid/hydraulic_ls.hpp"
#include "engine/sysid/identification_record.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::sysid {

/// Post-processes a full record. `known` supplies v0, Ps, PR and the sensor chain (gains and
/// noise rms) only; nothing else of it is used. Throws std::invalid_argument on inconsistent
/// input (record not matching settings, bad settings).
[[nodiscard]] IdentificationResult identify_from_record(const IdentificationRecord& rec,
                                                        const IdentificationSettings& settings,
                                                        const plant::PlantParams& known,
                                                        const HydraulicLsOptions& ls = {});

/// Plays the excitation on `plant` (after plant.reset()) for all blocks, recording every
/// sample, then post-processes. Convenience for `reproduce`, tests and benchmarks.
[[nodiscard]] IdentificationResult identify(io::Plant& plant,
                                            const IdentificationSettings& settings,
                                            const plant::PlantParams& known,
                                            const HydraulicLsOptions& ls = {});

/// Records the excitation on `plant` without post-processing (plant.reset() first).
[[nodiscard]] IdentificationRecord record_identification(io::Plant& plant,
                                                         const IdentificationSettings& settings);

/// The IF treatment of step 4 on a forward response h (frf or voltage response): returns
/// 1/h in band with the coherence shrinkage, zero elsewhere.
[[nodiscard]] std::vector<std::complex<double>> regularised_inverse(
    const std::vector<double>& freq_hz, const std::vector<std::complex<double>>& h,
    const std::vector<double>& coherence, double band_lo_hz, double band_hi_hz,
    double coherence_floor);

/// Linear interpolation of a response sampled on the uniform grid freq_hz (as stored in a
/// FrequencyResponse) at f_hz; zero outside the grid. Use it to put IF on another FFT grid.
[[nodiscard]] std::complex<double> interpolate(const std::vector<double>& freq_hz,
                                               const std::vector<std::complex<double>>& h,
                                               double f_hz) noexcept;

}  // namespace shakelab::sysid

#pragma once
/// @file The identification excitation (paper Section 3.2.1): blocks of gaussian random
/// servovalve voltage, flat in band, excited over the first duty_cycle of each block, zero
/// after. Off-line (allocates).
#include <cstddef>
#include <vector>

#include "engine/sysid/identification_result.hpp"

namespace shakelab::sysid {

/// Samples per block, round(block_duration_s / dt_s).
[[nodiscard]] std::size_t block_samples(const IdentificationSettings& s, double dt_s);

/// Samples of the rest record before the first block, round(rest_duration_s / dt_s).
[[nodiscard]] std::size_t rest_samples(const IdentificationSettings& s, double dt_s);

/// Amplitude factor of the shaped excitation over the flat one at f_hz: sqrt(1 + (f/fc)^2)
/// for ExcitationKind::kShaped, 1 for kFlat.
[[nodiscard]] double shaped_gain(const IdentificationSettings& s, double f_hz);

/// Throws std::invalid_argument, naming the offending numbers, unless blocks >= 1,
/// block_duration_s > 0, 0 <= band_lo < band_hi <= Nyquist, amplitude_v > 0, 0 < duty <= 1,
/// 0 <= coherence_floor < 1, a block holds at least 16 samples, shaped_corner_hz > 0 (shaped),
/// rest_duration_s >= 0 (and 0 or at least 64 samples), auto_h1_bias_threshold > 0.
void validate(const IdentificationSettings& s, double dt_s);

/// One block (index 0..blocks-1) of the excitation, in volts:
/// band_limited_random over the whole block (random phase, bins band_lo..band_hi, seed
/// mix_seed(settings.seed, block)), times the unit square of duty `duty_cycle`, minus its mean
/// over the excited part (so the net flow of the block is zero and the table, an integrator of
/// flow, does not random-walk from block to block; this only removes content below
/// 1/(duty*block_duration)), then scaled so that max|u| = amplitude_v exactly. kShaped: the
/// same draw with its spectrum multiplied by shaped_gain() before the gate, then scaled by the
/// flat drive's factor (so below the corner the two agree bin for bin; the peak exceeds
/// amplitude_v).
[[nodiscard]] std::vector<double> excitation_block(const IdentificationSettings& s, double dt_s,
                                                   int block);

/// All blocks back to back: blocks * block_samples() voltages at dt_s (the rest record that
/// precedes them is not part of it).
[[nodiscard]] std::vector<double> identification_excitation(const IdentificationSettings& s,
                                                            double dt_s);

}  // namespace shakelab::sysid

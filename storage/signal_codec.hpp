#pragma once
/// @file
/// Lossless compression of archived float64 time histories (Debian's libzstd).
///
/// A run's signals are smooth, band-limited float64 series: the sign, exponent and high
/// mantissa bytes of neighbouring samples are nearly equal, the low mantissa bytes are noise.
/// Byte shuffling (one plane per byte of the IEEE-754 word, as Blosc and HDF5's shuffle filter
/// do) puts the compressible bytes together; delta coding (the difference of neighbouring
/// 64-bit patterns, modulo 2^64) shrinks them further where the signal changes slowly. Both are
/// exact bit transforms, so any value, NaN payloads and -0.0 included, comes back bit for bit.
/// encode_signal() tries the codecs and keeps the smallest; the codec's name is stored with the
/// data. Not RT-safe (allocates; ~tens of ms for a 20 s run).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace shakelab::storage {

/// Codec names as stored in run_signals.codec.
inline constexpr std::string_view kCodecRaw = "f64le";  ///< little-endian float64, 8 B/sample
inline constexpr std::string_view kCodecZstd = "zstd";  ///< zstd of f64le
inline constexpr std::string_view kCodecShuffle = "zstd-shuffle";  ///< zstd of byte planes
/// zstd of the byte planes of the 64-bit differences of neighbouring samples' bit patterns.
inline constexpr std::string_view kCodecDeltaShuffle = "zstd-delta-shuffle";

struct EncodedSignal {
  std::string_view codec;  ///< one of the kCodec* names
  std::vector<std::byte> bytes;
};

/// Encodes with `codec`, or with the smallest of the compressing codecs when `codec` is empty
/// (falling back to kCodecRaw when nothing is smaller). std::invalid_argument for an unknown
/// codec name.
EncodedSignal encode_signal(std::span<const double> samples, std::string_view codec = {});

/// Inverse of encode_signal. `samples` is the stored sample count. Throws StorageError for an
/// unknown codec or data that does not decode to exactly `samples` values.
std::vector<double> decode_signal(std::string_view codec, std::span<const std::byte> bytes,
                                  std::int64_t samples);

}  // namespace shakelab::storage

#pragma once
/// @file
/// Encoding of numeric arrays as BLOBs: IEEE-754 float64, little-endian, 8 bytes per sample;
/// complex values interleaved (re, im), 16 bytes per sample. Bit-exact round trip (-0.0,
/// denormals, infinities and NaN payloads included) on any host byte order.

#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace shakelab::storage {

std::vector<std::byte> encode_f64(std::span<const double> values);
std::vector<std::byte> encode_c128(std::span<const std::complex<double>> values);

/// Throws StorageError if the size is not a multiple of 8 (resp. 16) bytes.
std::vector<double> decode_f64(std::span<const std::byte> bytes);
std::vector<std::complex<double>> decode_c128(std::span<const std::byte> bytes);

}  // namespace shakelab::storage

#include "storage/blob.hpp"

#include <bit>
#include <cstdint>
#include <string>

#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

void put_le(std::byte* out, double value) {
  const auto bits = std::bit_cast<std::uint64_t>(value);
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::byte>((bits >> (8 * i)) & 0xffu);
}

double get_le(const std::byte* in) {
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(in[i]) << (8 * i);
  return std::bit_cast<double>(bits);
}

}  // namespace

std::vector<std::byte> encode_f64(std::span<const double> values) {
  std::vector<std::byte> out(values.size() * 8);
  for (std::size_t i = 0; i < values.size(); ++i) put_le(out.data() + 8 * i, values[i]);
  return out;
}

std::vector<std::byte> encode_c128(std::span<const std::complex<double>> values) {
  std::vector<std::byte> out(values.size() * 16);
  for (std::size_t i = 0; i < values.size(); ++i) {
    put_le(out.data() + 16 * i, values[i].real());
    put_le(out.data() + 16 * i + 8, values[i].imag());
  }
  return out;
}

std::vector<double> decode_f64(std::span<const std::byte> bytes) {
  if (bytes.size() % 8 != 0) {
    throw StorageError("float64 BLOB of " + std::to_string(bytes.size()) +
                       " bytes is not a multiple of 8");
  }
  std::vector<double> out(bytes.size() / 8);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = get_le(bytes.data() + 8 * i);
  return out;
}

std::vector<std::complex<double>> decode_c128(std::span<const std::byte> bytes) {
  if (bytes.size() % 16 != 0) {
    throw StorageError("complex float64 BLOB of " + std::to_string(bytes.size()) +
                       " bytes is not a multiple of 16");
  }
  std::vector<std::complex<double>> out(bytes.size() / 16);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = {get_le(bytes.data() + 16 * i), get_le(bytes.data() + 16 * i + 8)};
  }
  return out;
}

}  // namespace shakelab::storage

#include "storage/signal_codec.hpp"

#include <zstd.h>

#include <bit>
#include <stdexcept>
#include <string>

#include "storage/blob.hpp"
#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

// zstd's default level: the noisy low mantissa bytes do not compress at any level; what the
// higher levels gain on the rest is not worth their time at archive-write time.
constexpr int kZstdLevel = 3;

// Byte planes of little-endian 64-bit words: plane b holds byte b of every word.
std::vector<std::byte> shuffle(std::span<const std::uint64_t> words) {
  const std::size_t n = words.size();
  std::vector<std::byte> out(8 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int b = 0; b < 8; ++b)
      out[b * n + i] = static_cast<std::byte>((words[i] >> (8 * b)) & 0xff);
  }
  return out;
}

std::vector<std::uint64_t> unshuffle(std::span<const std::byte> planes) {
  const std::size_t n = planes.size() / 8;
  std::vector<std::uint64_t> words(n, 0);
  for (int b = 0; b < 8; ++b) {
    for (std::size_t i = 0; i < n; ++i) {
      words[i] |= static_cast<std::uint64_t>(planes[b * n + i]) << (8 * b);
    }
  }
  return words;
}

std::vector<std::uint64_t> words_of(std::span<const double> samples) {
  std::vector<std::uint64_t> w(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) w[i] = std::bit_cast<std::uint64_t>(samples[i]);
  return w;
}

std::vector<std::byte> compress(std::span<const std::byte> in) {
  std::vector<std::byte> out(ZSTD_compressBound(in.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), kZstdLevel);
  if (ZSTD_isError(n)) throw StorageError(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<std::byte> decompress(std::span<const std::byte> in, std::size_t expected) {
  std::vector<std::byte> out(expected);
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n) || n != expected) {
    throw StorageError("corrupt signal data: zstd frame does not decode to " +
                       std::to_string(expected) + " bytes" +
                       (ZSTD_isError(n) ? std::string(" (") + ZSTD_getErrorName(n) + ")" : ""));
  }
  return out;
}

EncodedSignal encode_with(std::span<const double> samples, std::string_view codec) {
  if (codec == kCodecRaw) return {kCodecRaw, encode_f64(samples)};
  if (codec == kCodecZstd) return {kCodecZstd, compress(encode_f64(samples))};
  auto words = words_of(samples);
  if (codec == kCodecShuffle) return {kCodecShuffle, compress(shuffle(words))};
  if (codec == kCodecDeltaShuffle) {
    for (std::size_t i = words.size(); i-- > 1;) words[i] -= words[i - 1];
    return {kCodecDeltaShuffle, compress(shuffle(words))};
  }
  throw std::invalid_argument("unknown signal codec '" + std::string(codec) + "'");
}

}  // namespace

EncodedSignal encode_signal(std::span<const double> samples, std::string_view codec) {
  if (!codec.empty()) return encode_with(samples, codec);
  EncodedSignal best{kCodecRaw, encode_f64(samples)};
  for (std::string_view c : {kCodecShuffle, kCodecDeltaShuffle}) {
    EncodedSignal e = encode_with(samples, c);
    if (e.bytes.size() < best.bytes.size()) best = std::move(e);
  }
  return best;
}

std::vector<double> decode_signal(std::string_view codec, std::span<const std::byte> bytes,
                                  std::int64_t samples) {
  if (samples < 0) throw StorageError("negative sample count " + std::to_string(samples));
  const auto raw_size = static_cast<std::size_t>(samples) * 8;
  std::vector<double> out;
  if (codec == kCodecRaw) {
    out = decode_f64(bytes);
  } else if (codec == kCodecZstd) {
    out = decode_f64(decompress(bytes, raw_size));
  } else if (codec == kCodecShuffle || codec == kCodecDeltaShuffle) {
    auto words = unshuffle(decompress(bytes, raw_size));
    if (codec == kCodecDeltaShuffle) {
      for (std::size_t i = 1; i < words.size(); ++i) words[i] += words[i - 1];
    }
    out.resize(words.size());
    for (std::size_t i = 0; i < words.size(); ++i) out[i] = std::bit_cast<double>(words[i]);
  } else {
    throw StorageError("unknown signal codec '" + std::string(codec) + "'");
  }
  if (out.size() != static_cast<std::size_t>(samples)) {
    throw StorageError("signal data holds " + std::to_string(out.size()) + " samples, " +
                       std::to_string(samples) + " expected");
  }
  return out;
}

}  // namespace shakelab::storage

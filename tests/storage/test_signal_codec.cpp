// Signal compression: every codec returns the samples bit for bit (edge values, NaN payloads,
// signed zeros, a realistic noisy response); the automatic choice never stores more than the
// raw samples; corrupt or mislabelled data is refused, not decoded into garbage.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "storage/errors.hpp"
#include "storage/signal_codec.hpp"

namespace shakelab::storage {
namespace {

using Lim = std::numeric_limits<double>;

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i])) << i;
  }
}

// A 20 s, 10 kHz shake-table-like acceleration: a band-limited sum of sines plus sensor noise
// at 1e-4 of the signal (what makes float64 mantissas incompressible in their low bytes).
std::vector<double> noisy_response(std::size_t n) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 1e-4 * static_cast<double>(i);
    out[i] =
        1.3 * std::sin(2 * M_PI * 3.1 * t) + 0.4 * std::sin(2 * M_PI * 17.0 * t + 0.3) + noise(rng);
  }
  return out;
}

std::vector<double> edge_values() {
  return {0.0,
          -0.0,
          Lim::max(),
          Lim::lowest(),
          Lim::min(),
          Lim::denorm_min(),
          -Lim::denorm_min(),
          Lim::infinity(),
          -Lim::infinity(),
          std::bit_cast<double>(std::uint64_t{0x7ff8000000000123}),  // quiet NaN with payload
          std::bit_cast<double>(std::uint64_t{0xfff0000000000001}),  // signalling NaN, negative
          1.0,
          1.0 + Lim::epsilon(),
          1e-300,
          -2.5e300};
}

TEST(SignalCodec, EveryCodecRoundTripsBitExactly) {
  const std::vector<std::vector<double>> inputs{edge_values(), noisy_response(20000), {}, {42.0}};
  for (const auto codec : {kCodecRaw, kCodecZstd, kCodecShuffle, kCodecDeltaShuffle}) {
    for (const auto& in : inputs) {
      const auto enc = encode_signal(in, codec);
      EXPECT_EQ(enc.codec, codec);
      expect_same_bits(decode_signal(codec, enc.bytes, static_cast<std::int64_t>(in.size())), in);
    }
  }
}

TEST(SignalCodec, AutomaticChoiceIsTheSmallestAndCompressesRealisticSignals) {
  const auto in = noisy_response(200000);
  const auto chosen = encode_signal(in);
  for (const auto codec : {kCodecRaw, kCodecShuffle, kCodecDeltaShuffle}) {
    EXPECT_LE(chosen.bytes.size(), encode_signal(in, codec).bytes.size()) << codec;
  }
  // Shuffling must pay on a noisy float64 series (plain zstd barely compresses one).
  EXPECT_LT(encode_signal(in, kCodecShuffle).bytes.size(),
            encode_signal(in, kCodecZstd).bytes.size());
  EXPECT_LT(chosen.bytes.size(), in.size() * 8 * 9 / 10);
  expect_same_bits(decode_signal(chosen.codec, chosen.bytes, 200000), in);
  // A constant (an idle channel) compresses to almost nothing.
  const std::vector<double> idle(200000, 0.25);
  EXPECT_LT(encode_signal(idle).bytes.size(), 1000u);
}

TEST(SignalCodec, RefusesCorruptOrMislabelledData) {
  const auto in = noisy_response(1000);
  auto enc = encode_signal(in, kCodecShuffle);
  EXPECT_THROW(decode_signal(kCodecShuffle, enc.bytes, 999), StorageError);  // wrong count
  EXPECT_THROW(decode_signal("lz4", enc.bytes, 1000), StorageError);         // unknown codec
  EXPECT_THROW(encode_signal(in, "lz4"), std::invalid_argument);
  enc.bytes.resize(enc.bytes.size() / 2);  // truncated frame
  EXPECT_THROW(decode_signal(kCodecShuffle, enc.bytes, 1000), StorageError);
  const std::vector<std::byte> seven(7);
  EXPECT_THROW(decode_signal(kCodecRaw, seven, 1), StorageError);
}

}  // namespace
}  // namespace shakelab::storage

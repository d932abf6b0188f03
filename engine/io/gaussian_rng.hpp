#pragma once
/// @file A fast, seeded, allocation-free standard-normal generator for sensor noise:
/// xoshiro256** (Blackman & Vigna) for the bits, the Marsaglia-Tsang ziggurat (128 layers)
/// for the shape. Same seed, same sequence, on every platform with IEEE doubles.
#include <array>
#include <cstdint>

namespace shakelab::io {

class GaussianRng {
 public:
  explicit GaussianRng(std::uint64_t seed = 1) noexcept;
  /// Restarts the sequence from a seed (splitmix64 expands it into the 256-bit state).
  void seed(std::uint64_t seed) noexcept;
  /// Next 64 random bits. RT-safe.
  std::uint64_t next_u64() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in (0, 1). RT-safe.
  double uniform() noexcept;
  /// Standard normal N(0, 1). RT-safe, allocation-free (tables are members). The common case
  /// (98.8 % of draws: inside a layer of the ziggurat) is inline; the rest is normal_tail().
  double normal() noexcept {
    // Layer index from the low 7 bits, signed 32-bit abscissa from the high 32: independent
    // bits.
    const std::uint64_t r = next_u64();
    const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(r >> 32));
    const auto iz = static_cast<std::uint32_t>(r & 127u);
    const std::uint32_t abs_hz = hz < 0
                                     ? static_cast<std::uint32_t>(-(static_cast<std::int64_t>(hz)))
                                     : static_cast<std::uint32_t>(hz);
    if (abs_hz < kn_[iz]) return hz * wn_[iz];
    return normal_tail(hz, iz);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  double normal_tail(std::int32_t hz, std::uint32_t iz) noexcept;
  std::array<std::uint64_t, 4> s_{};
  std::array<std::uint32_t, 128> kn_{};
  std::array<double, 128> wn_{};
  std::array<double, 128> fn_{};
};

}  // namespace shakelab::io

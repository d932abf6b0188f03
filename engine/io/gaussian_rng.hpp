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
  std::uint64_t next_u64() noexcept;
  /// Uniform in (0, 1). RT-safe.
  double uniform() noexcept;
  /// Standard normal N(0, 1). RT-safe, allocation-free (tables are members).
  double normal() noexcept;

 private:
  double normal_tail(std::int32_t hz, std::uint32_t iz) noexcept;
  std::array<std::uint64_t, 4> s_{};
  std::array<std::uint32_t, 128> kn_{};
  std::array<double, 128> wn_{};
  std::array<double, 128> fn_{};
};

}  // namespace shakelab::io

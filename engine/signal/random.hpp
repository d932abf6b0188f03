#pragma once
/// @file Platform-independent pseudo-random numbers for reproducible signals: the same seed
/// gives the same bits on every compiler (std::normal_distribution does not promise that).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace shakelab::signal {

/// SplitMix64 finaliser: derives well-separated sub-seeds (e.g. one per identification block).
[[nodiscard]] constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Standard normal deviates by Box-Muller over mt19937_64 (both fully specified).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  /// Uniform on (0, 1).
  double uniform() noexcept {
    return (static_cast<double>(rng_() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double operator()() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double th = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(th);
    has_spare_ = true;
    return r * std::cos(th);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace shakelab::signal

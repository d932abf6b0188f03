#include "engine/io/gaussian_rng.hpp"

#include <cmath>
#include <cstdlib>

namespace shakelab::io {
namespace {

inline std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr double kR = 3.442619855899;  // start of the tail of the 128-layer ziggurat

}  // namespace

GaussianRng::GaussianRng(std::uint64_t seed_value) noexcept {
  // Ziggurat tables (Marsaglia & Tsang 2000, RNOR with 128 layers).
  const double m1 = 2147483648.0;
  const double vn = 9.91256303526217e-3;
  double dn = kR;
  double tn = dn;
  const double q = vn / std::exp(-0.5 * dn * dn);
  kn_[0] = static_cast<std::uint32_t>((dn / q) * m1);
  kn_[1] = 0;
  wn_[0] = q / m1;
  wn_[127] = dn / m1;
  fn_[0] = 1.0;
  fn_[127] = std::exp(-0.5 * dn * dn);
  for (int i = 126; i >= 1; --i) {
    dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
    kn_[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
    tn = dn;
    fn_[i] = std::exp(-0.5 * dn * dn);
    wn_[i] = dn / m1;
  }
  seed(seed_value);
}

void GaussianRng::seed(std::uint64_t seed_value) noexcept {
  std::uint64_t x = seed_value;
  for (auto& w : s_) w = splitmix64(x);
}

double GaussianRng::uniform() noexcept {
  // 53 random bits, shifted by half an ulp so 0 is never returned (log() below).
  return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53;
}

double GaussianRng::normal_tail(std::int32_t hz, std::uint32_t iz) noexcept {
  for (;;) {
    double x = hz * wn_[iz];
    if (iz == 0) {
      double y = 0.0;
      do {
        x = -std::log(uniform()) / kR;
        y = -std::log(uniform());
      } while (y + y < x * x);
      return hz > 0 ? kR + x : -kR - x;
    }
    if (fn_[iz] + uniform() * (fn_[iz - 1] - fn_[iz]) < std::exp(-0.5 * x * x)) return x;
    const std::uint64_t r = next_u64();
    hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(r >> 32));
    iz = static_cast<std::uint32_t>(r & 127u);
    const std::uint32_t abs_hz = hz < 0
                                     ? static_cast<std::uint32_t>(-(static_cast<std::int64_t>(hz)))
                                     : static_cast<std::uint32_t>(hz);
    if (abs_hz < kn_[iz]) return hz * wn_[iz];
  }
}

}  // namespace shakelab::io

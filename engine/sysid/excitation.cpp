#include "engine/sysid/excitation.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/signal/random.hpp"
#include "engine/signal/reference.hpp"
#include "engine/signal/stats.hpp"
#include "engine/sysid/two_lanes.hpp"

namespace shakelab::sysid {

std::size_t block_samples(const IdentificationSettings& s, double dt_s) {
  return static_cast<std::size_t>(std::llround(s.block_duration_s / dt_s));
}

void validate(const IdentificationSettings& s, double dt_s) {
  std::ostringstream os;
  if (!(dt_s > 0.0)) os << "dt_s must be > 0 (got " << dt_s << "); ";
  if (s.blocks < 1) os << "blocks must be >= 1 (got " << s.blocks << "); ";
  if (!(s.block_duration_s > 0.0)) {
    os << "block_duration_s must be > 0 (got " << s.block_duration_s << "); ";
  }
  if (!(s.band_lo_hz >= 0.0 && s.band_hi_hz > s.band_lo_hz)) {
    os << "need 0 <= band_lo_hz < band_hi_hz (got " << s.band_lo_hz << ", " << s.band_hi_hz
       << "); ";
  }
  if (dt_s > 0.0 && s.band_hi_hz > 0.5 / dt_s) {
    os << "band_hi_hz " << s.band_hi_hz << " above Nyquist " << 0.5 / dt_s << "; ";
  }
  if (!(s.amplitude_v > 0.0)) os << "amplitude_v must be > 0 (got " << s.amplitude_v << "); ";
  if (!(s.duty_cycle > 0.0 && s.duty_cycle <= 1.0)) {
    os << "duty_cycle must be in (0, 1] (got " << s.duty_cycle << "); ";
  }
  if (!(s.coherence_floor >= 0.0 && s.coherence_floor < 1.0)) {
    os << "coherence_floor must be in [0, 1) (got " << s.coherence_floor << "); ";
  }
  if (s.excitation == ExcitationKind::kShaped &&
      !(std::isfinite(s.shaped_corner_hz) && s.shaped_corner_hz > 0.0)) {
    os << "shaped_corner_hz must be > 0 (got " << s.shaped_corner_hz << "); ";
  }
  if (!(std::isfinite(s.rest_duration_s) && s.rest_duration_s >= 0.0)) {
    os << "rest_duration_s must be >= 0 (got " << s.rest_duration_s << "); ";
  }
  if (dt_s > 0.0 && s.rest_duration_s > 0.0 && rest_samples(s, dt_s) < 64) {
    os << "a rest record of " << s.rest_duration_s << " s at dt " << dt_s
       << " s holds fewer than 64 samples; ";
  }
  if (!(std::isfinite(s.auto_h1_bias_threshold) && s.auto_h1_bias_threshold > 0.0)) {
    os << "auto_h1_bias_threshold must be > 0 (got " << s.auto_h1_bias_threshold << "); ";
  }
  if (dt_s > 0.0 && s.block_duration_s > 0.0 && block_samples(s, dt_s) < 16) {
    os << "a block of " << s.block_duration_s << " s at dt " << dt_s
       << " s holds fewer than 16 samples; ";
  }
  const std::string msg = os.str();
  if (!msg.empty()) throw std::invalid_argument("IdentificationSettings: " + msg);
}

std::size_t rest_samples(const IdentificationSettings& s, double dt_s) {
  return static_cast<std::size_t>(std::llround(s.rest_duration_s / dt_s));
}

double shaped_gain(const IdentificationSettings& s, double f_hz) {
  if (s.excitation != ExcitationKind::kShaped) return 1.0;
  const double r = f_hz / s.shaped_corner_hz;
  return std::sqrt(1.0 + r * r);
}

std::vector<double> excitation_block(const IdentificationSettings& s, double dt_s, int block) {
  validate(s, dt_s);
  if (block < 0 || block >= s.blocks) {
    throw std::invalid_argument("excitation_block: block " + std::to_string(block) +
                                " outside 0.." + std::to_string(s.blocks - 1));
  }
  const std::size_t n = block_samples(s, dt_s);
  std::vector<double> u =
      signal::band_limited_random(n, dt_s, s.band_lo_hz, s.band_hi_hz,
                                  signal::mix_seed(s.seed, static_cast<std::uint64_t>(block)));
  const auto on = static_cast<std::size_t>(std::llround(s.duty_cycle * static_cast<double>(n)));
  auto gate = [&](std::vector<double>& x) {
    double mean = 0.0;
    for (std::size_t i = 0; i < on; ++i) mean += x[i];
    mean /= static_cast<double>(on);
    for (std::size_t i = 0; i < n; ++i) x[i] = i < on ? x[i] - mean : 0.0;
  };
  std::vector<double> shaped;
  if (s.excitation == ExcitationKind::kShaped) {
    // The same random draw with its spectrum times |1 + j f/fc|, so that below the corner it is
    // the flat drive bin for bin (and so moves the table as far) and above it the spool stroke
    // stays flat.
    signal::RealFft fft(n);
    std::vector<std::complex<double>> spec(fft.bins());
    fft.forward(u.data(), spec.data());
    const double df = 1.0 / (static_cast<double>(n) * dt_s);
    for (std::size_t k = 0; k < spec.size(); ++k)
      spec[k] *= shaped_gain(s, static_cast<double>(k) * df);
    shaped.resize(n);
    fft.inverse(spec.data(), shaped.data());
    gate(shaped);
  }
  gate(u);
  // The flat drive's scale (peak = amplitude_v) applies to both.
  const double g = s.amplitude_v / signal::peak_abs(u);
  if (!shaped.empty()) u.swap(shaped);
  for (double& v : u) v *= g;
  return u;
}

std::vector<double> identification_excitation(const IdentificationSettings& s, double dt_s) {
  validate(s, dt_s);
  const std::size_t n = block_samples(s, dt_s);
  std::vector<double> all;
  all.reserve(n * static_cast<std::size_t>(s.blocks));
  // Blocks are independent draws (a seed each): two at a time on two cores, kept in order.
  std::vector<double> lanes[2];
  for_each_block_two_lanes(
      s.blocks, [&](int b, int lane) { lanes[lane] = excitation_block(s, dt_s, b); },
      [&](int /*b*/, int lane) { all.insert(all.end(), lanes[lane].begin(), lanes[lane].end()); });
  return all;
}

}  // namespace shakelab::sysid

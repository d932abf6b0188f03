#include "engine/control/low_frequency_if.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace shakelab::control {

std::complex<double> LowFrequencyModel::impedance(double freq_hz) const {
  const double w = 2.0 * std::numbers::pi * freq_hz;
  return {damping_ns_m, w * (mass_kg - mass_w2_kg_s2 * w * w)};
}

LowFrequencyModel fit_low_frequency(const sysid::FrequencyResponse& r,
                                    const LowFrequencyOptions& o) {
  if (!(o.fit_lo_hz > 0.0 && o.fit_hi_hz > o.fit_lo_hz && o.blend_lo_hz > 0.0 &&
        o.blend_hi_hz > o.blend_lo_hz)) {
    std::ostringstream os;
    os << "fit_low_frequency: need 0 < fit_lo < fit_hi and 0 < blend_lo < blend_hi; got fit "
       << o.fit_lo_hz << ".." << o.fit_hi_hz << ", blend " << o.blend_lo_hz << ".."
       << o.blend_hi_hz;
    throw std::invalid_argument(os.str());
  }
  // Imaginary part: w M0 - w^3 M2; real part: C. The unshrunk inverse 1/FRF is fitted (the
  // stored IF is already shrunk where the coherence is low).
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  double cw = 0.0, cs = 0.0;
  int lines = 0;
  for (std::size_t k = 0; k < r.freq_hz.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f < o.fit_lo_hz || f > o.fit_hi_hz || std::abs(r.frf[k]) == 0.0) continue;
    const double g = std::clamp(r.coherence[k], 0.0, 0.999);
    const double wt = g / (1.0 - g);  // inverse of the FRF's relative variance (Bendat)
    const std::complex<double> z = 1.0 / r.frf[k];
    const double w = 2.0 * std::numbers::pi * f;
    // Relative weighting: divide each row by the size of the quantity it fits.
    const Eigen::Vector2d row(1.0, -w * w);
    const double y = z.imag() / w;
    ata += wt * row * row.transpose();
    atb += wt * row * y;
    cs += wt * z.real();
    cw += wt;
    ++lines;
  }
  if (lines < 3 || !(cw > 0.0)) {
    std::ostringstream os;
    os << "fit_low_frequency: " << lines << " usable lines in " << o.fit_lo_hz << ".."
       << o.fit_hi_hz << " Hz, need 3";
    throw std::invalid_argument(os.str());
  }
  const Eigen::Vector2d m = ata.ldlt().solve(atb);
  LowFrequencyModel out;
  out.mass_kg = m[0];
  out.mass_w2_kg_s2 = m[1];
  out.damping_ns_m = cs / cw;
  return out;
}

sysid::FrequencyResponse extend_low_frequency(const sysid::FrequencyResponse& r,
                                              const LowFrequencyOptions& o) {
  const LowFrequencyModel m = fit_low_frequency(r, o);
  sysid::FrequencyResponse out = r;
  const double span = std::log(o.blend_hi_hz / o.blend_lo_hz);
  for (std::size_t k = 0; k < r.freq_hz.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f >= o.blend_hi_hz) break;
    if (!(f > 0.0)) continue;  // no DC drive
    // Weight of the identification: 0 below blend_lo, 1 above blend_hi.
    const double s = f <= o.blend_lo_hz ? 0.0 : std::log(f / o.blend_lo_hz) / span;
    const double w = 0.5 - 0.5 * std::cos(std::numbers::pi * std::clamp(s, 0.0, 1.0));
    const std::complex<double> measured = std::abs(r.frf[k]) > 0.0 ? 1.0 / r.frf[k] : 0.0;
    const std::complex<double> z = w * measured + (1.0 - w) * m.impedance(f);
    out.inv[k] = z;
    out.frf[k] = std::abs(z) > 0.0 ? 1.0 / z : 0.0;
  }
  return out;
}

}  // namespace shakelab::control

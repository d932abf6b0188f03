#include "engine/sysid/noise_floor.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/signal/fft.hpp"

namespace shakelab::sysid {
namespace {

// x minus its least-squares line.
std::vector<double> detrended(const double* x, std::size_t n) {
  const double nd = static_cast<double>(n);
  double st = 0, sx = 0, stt = 0, stx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i);
    st += t;
    sx += x[i];
    stt += t * t;
    stx += t * x[i];
  }
  const double den = nd * stt - st * st;
  const double b = den != 0.0 ? (nd * stx - st * sx) / den : 0.0;
  const double a = (sx - b * st) / nd;
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = x[i] - a - b * static_cast<double>(i);
  return out;
}

double rms_detrended(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const auto d = detrended(x.data(), x.size());
  double s = 0.0;
  for (double v : d) s += v * v;
  return std::sqrt(s / static_cast<double>(d.size()));
}

}  // namespace

NoiseFloor measure_noise_floor(const IdentificationRecord::Rest& rest, double dt_s,
                               double area_m2) {
  NoiseFloor nf;
  const std::size_t n = rest.size();
  if (n < 2) return nf;
  nf.measured = true;
  nf.duration_s = static_cast<double>(n) * dt_s;
  nf.accel_rms_m_s2 = rms_detrended(rest.a_m_s2);
  nf.displacement_rms_m = rms_detrended(rest.x_m);
  nf.p1_rms_pa = rms_detrended(rest.p1_pa);
  nf.p2_rms_pa = rms_detrended(rest.p2_pa);
  nf.spool_rms_m = rms_detrended(rest.spool_m);
  std::vector<double> f(n);
  for (std::size_t i = 0; i < n; ++i) f[i] = area_m2 * (rest.p1_pa[i] - rest.p2_pa[i]);
  nf.force_rms_n = rms_detrended(f);
  return nf;
}

NoiseSpectra rest_noise_spectra(const IdentificationRecord::Rest& rest, double dt_s, double area_m2,
                                std::size_t block_len, std::size_t bins, double ratio_from_hz) {
  const std::size_t n = rest.size();
  if (n < 64 || !(dt_s > 0.0) || block_len < 2) {
    throw std::invalid_argument(
        "rest_noise_spectra: need >= 64 rest samples, dt > 0, block >= 2 (got " +
        std::to_string(n) + " samples)");
  }
  const std::size_t seg = std::min<std::size_t>(n / 4 < 64 ? n : n / 4,
                                                static_cast<std::size_t>(std::llround(0.5 / dt_s)));
  const std::size_t hop = std::max<std::size_t>(1, seg / 2);
  std::vector<double> w(seg);
  double u = 0.0;
  for (std::size_t i = 0; i < seg; ++i) {
    w[i] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                 static_cast<double>(seg)));
    u += w[i] * w[i];
  }
  signal::RealFft fft(seg);
  std::vector<std::complex<double>> spec(fft.bins());
  std::vector<double> pf(fft.bins(), 0.0), pa(fft.bins(), 0.0), buf(seg);
  std::vector<double> force(n);
  for (std::size_t i = 0; i < n; ++i) force[i] = area_m2 * (rest.p1_pa[i] - rest.p2_pa[i]);
  int segments = 0;
  for (std::size_t o = 0; o + seg <= n; o += hop, ++segments) {
    using Pair = std::pair<const std::vector<double>*, std::vector<double>*>;
    for (auto [src, dst] : {Pair{&force, &pf}, Pair{&rest.a_m_s2, &pa}}) {
      const auto d = detrended(src->data() + o, seg);
      for (std::size_t i = 0; i < seg; ++i) buf[i] = d[i] * w[i];
      fft.forward(buf.data(), spec.data());
      for (std::size_t k = 0; k < spec.size(); ++k) (*dst)[k] += std::norm(spec[k]);
    }
  }
  // <|X_w,k|^2> / sum(w^2) is the per-sample variance density (sigma^2 for white noise); an
  // unnormalised DFT of block_len samples carries block_len times that.
  const double to_block = static_cast<double>(block_len) / (u * segments);
  const double df_seg = 1.0 / (static_cast<double>(seg) * dt_s);
  const double df_blk = 1.0 / (static_cast<double>(block_len) * dt_s);
  NoiseSpectra out;
  out.measured = true;
  out.force.assign(bins, 0.0);
  out.accel.assign(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k) {
    // Bin 0 of a detrended Hann segment is meaningless; start the interpolation at bin 1.
    const double s = std::max(1.0, static_cast<double>(k) * df_blk / df_seg);
    const auto j = std::min(static_cast<std::size_t>(s), pf.size() - 2);
    const double t = std::clamp(s - static_cast<double>(j), 0.0, 1.0);
    out.force[k] = to_block * ((1.0 - t) * pf[j] + t * pf[j + 1]);
    out.accel[k] = to_block * ((1.0 - t) * pa[j] + t * pa[j + 1]);
  }
  if (ratio_from_hz > 0.0) {
    double sa = 0.0, sf = 0.0;
    for (std::size_t j = 1; j < pf.size(); ++j) {
      const double f = static_cast<double>(j) * df_seg;
      if (f < ratio_from_hz || f > 0.4 / dt_s) continue;
      sa += pa[j];
      sf += pf[j];
    }
    if (sa > 0.0 && sf > 0.0) out.sensor_ratio = sa / sf;
  }
  return out;
}

NoiseSpectra declared_noise_spectra(const plant::SensorParams& s, double area_m2,
                                    std::size_t block_len, std::size_t bins) {
  const double sf = area_m2 * std::sqrt(2.0) * s.pressure_gain_pa_v * s.noise_rms_v;
  const double sa = s.accel_gain_m_s2_v * s.noise_rms_v;
  const double n = static_cast<double>(block_len);
  NoiseSpectra out;
  out.force.assign(bins, n * sf * sf);
  out.accel.assign(bins, n * sa * sa);
  return out;
}

}  // namespace shakelab::sysid

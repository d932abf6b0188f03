#include "engine/control/drive_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/control/drive.hpp"
#include "engine/signal/fft.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::control {
namespace {

template <typename... Args>
[[noreturn]] void fail(Args&&... args) {
  std::ostringstream os;
  os << "refine_drive: ";
  (os << ... << args);
  throw std::invalid_argument(os.str());
}

}  // namespace

LoopModel LoopModel::from(const sysid::HydraulicEstimate& h, double chamber_volume_m3,
                          double supply_pressure_pa, double return_pressure_pa, TvcGains gains,
                          double dt_s) {
  LoopModel m;
  m.spool_gain_m_v = h.spool_gain_m_v;
  // Eq 11 at rest at mid-stroke: P1 = P2 = (Ps + PR)/2, V1 = V2 = v0, both orifice terms equal.
  const double dp = std::max(0.0, 0.5 * (supply_pressure_pa - return_pressure_pa));
  m.force_rate_gain_n_s_m =
      2.0 * h.bulk_modulus_pa * h.area_m2 * h.flow_gain * std::sqrt(dp) / chamber_volume_m3;
  m.gains = gains;
  m.dt_s = dt_s;
  return m;
}

std::vector<std::complex<double>> tvc_loop_gain(const sysid::FrequencyResponse& frf,
                                                const LoopModel& m) {
  std::vector<std::complex<double>> l(frf.freq_hz.size(), 0.0);
  const std::complex<double> j(0.0, 1.0);
  for (std::size_t i = 0; i < l.size(); ++i) {
    const double w = 2.0 * std::numbers::pi * frf.freq_hz[i];
    if (!(w > 0.0)) continue;
    const std::complex<double> s = j * w;
    const std::complex<double> k = m.gains.ka + m.gains.kv / s + m.gains.kd / (s * s);
    l[i] =
        m.spool_gain_m_v * m.force_rate_gain_n_s_m * frf.frf[i] * k * std::exp(-1.5 * s * m.dt_s);
  }
  return l;
}

std::vector<double> coherence_on_grid(std::span<const double> x, std::span<const double> y,
                                      std::size_t segment, std::size_t nfft) {
  const std::size_t bins = nfft / 2 + 1;
  std::vector<double> out(bins, 0.0);
  const std::size_t n = std::min(x.size(), y.size());
  if (segment < 4 || n < segment) return out;
  signal::RealFft fft(segment);
  std::vector<double> w(segment), bx(segment), by(segment);
  for (std::size_t i = 0; i < segment; ++i) {
    w[i] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                 static_cast<double>(segment)));
  }
  const std::size_t sb = fft.bins();
  std::vector<std::complex<double>> X(sb), Y(sb), sxy(sb, 0.0);
  std::vector<double> sxx(sb, 0.0), syy(sb, 0.0);
  for (std::size_t start = 0; start + segment <= n; start += segment / 2) {
    for (std::size_t i = 0; i < segment; ++i) {
      bx[i] = x[start + i] * w[i];
      by[i] = y[start + i] * w[i];
    }
    fft.forward(bx.data(), X.data());
    fft.forward(by.data(), Y.data());
    for (std::size_t k = 0; k < sb; ++k) {
      sxx[k] += std::norm(X[k]);
      syy[k] += std::norm(Y[k]);
      sxy[k] += std::conj(X[k]) * Y[k];
    }
  }
  std::vector<double> g(sb, 0.0);
  for (std::size_t k = 0; k < sb; ++k) {
    const double d = sxx[k] * syy[k];
    g[k] = d > 0.0 ? std::norm(sxy[k]) / d : 0.0;
  }
  // Segment line k sits at k / (segment dt); grid bin b at b / (nfft dt).
  const double ratio = static_cast<double>(segment) / static_cast<double>(nfft);
  for (std::size_t b = 0; b < bins; ++b) {
    const double pos = static_cast<double>(b) * ratio;
    const auto k = static_cast<std::size_t>(pos);
    if (k + 1 >= sb) {
      out[b] = g[sb - 1];
      continue;
    }
    const double f = pos - static_cast<double>(k);
    out[b] = g[k] * (1.0 - f) + g[k + 1] * f;
  }
  return out;
}

std::vector<double> refine_drive(std::span<const double> drive_n_s,
                                 std::span<const double> played_ref_m_s2,
                                 std::span<const double> measured_m_s2, double level, double dt_s,
                                 const sysid::FrequencyResponse& frf, const LoopModel& loop,
                                 const RefinementOptions& o, RefinementReport* report) {
  const std::size_t n = drive_n_s.size();
  if (played_ref_m_s2.size() != n || measured_m_s2.size() != n || n < 16) {
    fail("drive, played reference and measured acceleration need the same length >= 16; got ", n,
         ", ", played_ref_m_s2.size(), ", ", measured_m_s2.size());
  }
  if (!(level > 0.0) || !std::isfinite(level)) fail("level must be > 0, got ", level);
  if (!(dt_s > 0.0)) fail("dt_s must be > 0, got ", dt_s);
  if (!(o.relaxation > 0.0 && o.relaxation <= 1.0) || !(o.band_lo_hz >= 0.0) ||
      !(o.band_hi_hz > o.band_lo_hz) || !(o.coherence_segment_s > 0.0) ||
      !(o.min_coherence >= 0.0 && o.min_coherence < 1.0)) {
    fail("bad options: relaxation ", o.relaxation, ", band ", o.band_lo_hz, "..", o.band_hi_hz,
         ", segment ", o.coherence_segment_s, " s, min coherence ", o.min_coherence);
  }
  const std::size_t nfft = signal::next_fast_size(2 * n);
  const double df = 1.0 / (static_cast<double>(nfft) * dt_s);
  signal::RealFft fft(nfft);
  std::vector<double> buf(nfft, 0.0);
  for (std::size_t i = 0; i < n; ++i) buf[i] = (played_ref_m_s2[i] - measured_m_s2[i]) / level;
  std::vector<std::complex<double>> e(fft.bins());
  fft.forward(buf.data(), e.data());

  const auto inv = interpolate_response(frf.freq_hz, frf.inv, fft.bins(), df);
  const auto l_model = tvc_loop_gain(frf, loop);
  const auto l = interpolate_response(frf.freq_hz, l_model, fft.bins(), df);
  const auto seg = static_cast<std::size_t>(std::llround(o.coherence_segment_s / dt_s));
  const auto gamma2 = coherence_on_grid(played_ref_m_s2, measured_m_s2, std::min(seg, n), nfft);

  // The error's power per line, smoothed, for the Wiener weight (prefix sums: O(bins)).
  std::vector<double> wiener(fft.bins(), 1.0);
  if (o.noise_rms_m_s2 > 0.0) {
    const double noise_line =
        static_cast<double>(n) * o.noise_rms_m_s2 * o.noise_rms_m_s2 / (level * level);
    const auto half = static_cast<std::size_t>(std::max(1.0, std::round(o.smoothing_hz / df)));
    std::vector<double> prefix(e.size() + 1, 0.0);
    for (std::size_t k = 0; k < e.size(); ++k) prefix[k + 1] = prefix[k] + std::norm(e[k]);
    for (std::size_t k = 1; k < e.size(); ++k) {
      const std::size_t lo = k > half ? k - half : 1, hi = std::min(e.size() - 1, k + half);
      const double mean = (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi + 1 - lo);
      wiener[k] = mean > 0.0 ? std::max(0.0, 1.0 - noise_line / mean) : 0.0;
    }
  }
  std::vector<std::complex<double>> corr(fft.bins(), 0.0);
  double wsum = 0.0;
  std::size_t lines = 0;
  for (std::size_t k = 1; k < corr.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    if (f < o.band_lo_hz || f > o.band_hi_hz) continue;
    const double w = (gamma2[k] >= o.min_coherence ? gamma2[k] : 0.0) * wiener[k];
    wsum += w;
    ++lines;
    corr[k] = o.relaxation * w * inv[k] * (1.0 + l[k]) * e[k];
  }
  fft.inverse(corr.data(), buf.data());
  std::vector<double> out(drive_n_s.begin(), drive_n_s.end());
  double c2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    out[i] += buf[i];
    c2 += buf[i] * buf[i];
  }
  if (report) {
    double e2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = (played_ref_m_s2[i] - measured_m_s2[i]) / level;
      e2 += d * d;
    }
    report->error_rms_m_s2 = std::sqrt(e2 / static_cast<double>(n));
    report->correction_rms_n_s = std::sqrt(c2 / static_cast<double>(n));
    report->mean_weight_in_band = lines ? wsum / static_cast<double>(lines) : 0.0;
  }
  return out;
}

}  // namespace shakelab::control

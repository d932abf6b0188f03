#include "engine/sysid/identification.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/sysid/excitation.hpp"
#include "engine/sysid/noise_floor.hpp"
#include "engine/sysid/spectral.hpp"
#include "engine/sysid/two_lanes.hpp"

namespace shakelab::sysid {
namespace {

FrequencyResponse truncate_response(const std::vector<std::complex<double>>& h_full,
                                    const std::vector<double>& coh_full, double df,
                                    std::size_t bins) {
  FrequencyResponse r;
  r.freq_hz.resize(bins);
  r.af.assign(h_full.begin(), h_full.begin() + static_cast<std::ptrdiff_t>(bins));
  r.coherence.assign(coh_full.begin(), coh_full.begin() + static_cast<std::ptrdiff_t>(bins));
  for (std::size_t k = 0; k < bins; ++k) r.freq_hz[k] = static_cast<double>(k) * df;
  return r;
}

const char* name(Estimator e) {
  switch (e) {
    case Estimator::kH1:
      return "H1";
    case Estimator::kH2:
      return "H2";
    case Estimator::kHv:
      return "Hv";
    case Estimator::kAuto:
      return "auto";
  }
  return "?";
}

std::string fmt(double v, int digits = 3) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

// Bands of the quality report: decades and the 40/80 Hz edges where the drive's error lives,
// clipped to the identification band.
std::vector<BandQuality> quality_bands(double lo, double hi) {
  std::vector<double> edges{lo};
  for (double e : {1.0, 10.0, 40.0, 80.0}) {
    if (e > lo && e < hi) edges.push_back(e);
  }
  edges.push_back(hi);
  std::vector<BandQuality> out;
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) out.push_back({edges[i], edges[i + 1]});
  return out;
}

double snr_db(double signal, double noise) {
  if (!(noise > 0.0)) return 200.0;
  return std::clamp(10.0 * std::log10(std::max(signal, 1e-300) / noise), -200.0, 200.0);
}

// Per-band SNR, H1 bias and excitation figures into q.bands. The signal part of an auto
// spectrum is what stands above the noise floor (Gxx - Nxx, >= 0).
void fill_bands(IdentificationQuality& q, const CrossSpectra& sfa, const CrossSpectra& sua,
                const NoiseSpectra& noise, const std::vector<double>& coh, std::size_t n,
                double duty) {
  q.bands = quality_bands(q.band_lo_hz, q.band_hi_hz);
  for (auto& b : q.bands) {
    double sx = 0, nx = 0, sy = 0, ny = 0, c = 0, uu = 0;
    int count = 0;
    for (std::size_t k = 1; k < sfa.gxx.size() && k < noise.force.size(); ++k) {
      const double f = static_cast<double>(k) * sfa.df_hz;
      if (f < b.lo_hz || f >= b.hi_hz) continue;
      sx += std::max(sfa.gxx[k] - noise.force[k], 0.0);
      nx += noise.force[k];
      sy += std::max(sfa.gyy[k] - noise.accel[k], 0.0);
      ny += noise.accel[k];
      c += coh[k];
      uu += 2.0 * sua.gxx[k];
      ++count;
    }
    b.force_snr_db = snr_db(sx, nx);
    b.accel_snr_db = snr_db(sy, ny);
    b.h1_bias = sx > 0.0 ? nx / sx : (nx > 0.0 ? 1e6 : 0.0);
    b.mean_coherence = count > 0 ? c / count : 0.0;
    // Parseval over one block, then referred to its excited part.
    const double nn = static_cast<double>(n);
    b.excitation_rms_v = std::sqrt(uu / (nn * nn) / duty);
  }
}

// The kAuto rule: Hv when some band's H1 bias (Nxx/Sxx of the force channel) exceeds the
// threshold, H1 otherwise; the reason in words, with the numbers.
Estimator choose_estimator(const IdentificationQuality& q, const IdentificationSettings& s,
                           bool measured, std::string& reason) {
  const BandQuality* worst = nullptr;
  for (const auto& b : q.bands) {
    if (!worst || b.h1_bias > worst->h1_bias) worst = &b;
  }
  const std::string source = measured ? "the noise floor measured at rest"
                                      : "the noise the sensor chain declares (no rest record)";
  const std::string threshold = fmt(100.0 * s.auto_h1_bias_threshold) + " %";
  if (!worst || !(worst->h1_bias > s.auto_h1_bias_threshold)) {
    reason = "auto chose H1: input (force) noise is not significant; by " + source +
             ", H1 underestimates |AF| by at most " + fmt(100.0 * (worst ? worst->h1_bias : 0.0)) +
             " % in any band (threshold " + threshold + ")";
    return Estimator::kH1;
  }
  reason = "auto chose Hv: input (force) noise is significant; by " + source +
           ", H1 would underestimate |AF| by " + fmt(100.0 * worst->h1_bias) + " % in " +
           fmt(worst->lo_hz) + "-" + fmt(worst->hi_hz) + " Hz (force SNR " +
           fmt(worst->force_snr_db) + " dB; threshold " + threshold + ")";
  return Estimator::kHv;
}

}  // namespace

std::vector<std::complex<double>> regularised_inverse(const std::vector<double>& freq_hz,
                                                      const std::vector<std::complex<double>>& h,
                                                      const std::vector<double>& coherence,
                                                      double band_lo_hz, double band_hi_hz,
                                                      double coherence_floor) {
  std::vector<std::complex<double>> inv(h.size(), 0.0);
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double f = freq_hz[k];
    if (k == 0 || f < band_lo_hz || f > band_hi_hz || !(std::abs(h[k]) > 0.0)) continue;
    const double g2 = coherence[k];
    const double w = (coherence_floor > 0.0 && g2 < coherence_floor) ? g2 / coherence_floor : 1.0;
    inv[k] = w / h[k];
  }
  return inv;
}

std::complex<double> interpolate(const std::vector<double>& freq_hz,
                                 const std::vector<std::complex<double>>& h, double f_hz) noexcept {
  if (freq_hz.size() < 2 || h.size() != freq_hz.size()) return 0.0;
  const double df = freq_hz[1] - freq_hz[0];
  const double s = (f_hz - freq_hz[0]) / df;
  if (s < 0.0 || s > static_cast<double>(freq_hz.size() - 1)) return 0.0;
  const auto i = std::min(static_cast<std::size_t>(s), freq_hz.size() - 2);
  const double t = s - static_cast<double>(i);
  return (1.0 - t) * h[i] + t * h[i + 1];
}

IdentificationResult identify_from_record(const IdentificationRecord& rec,
                                          const IdentificationSettings& settings,
                                          const plant::PlantParams& known,
                                          const HydraulicLsOptions& ls) {
  validate(settings, rec.dt_s);
  if (rec.blocks != settings.blocks || rec.block_len != block_samples(settings, rec.dt_s) ||
      rec.size() != rec.block_len * static_cast<std::size_t>(rec.blocks)) {
    std::ostringstream os;
    os << "identify_from_record: record (" << rec.blocks << " blocks x " << rec.block_len
       << " samples, " << rec.size() << " stored) does not match settings (" << settings.blocks
       << " blocks x " << block_samples(settings, rec.dt_s) << ")";
    throw std::invalid_argument(os.str());
  }
  IdentificationResult res;
  res.settings = settings;
  res.hydraulics = identify_hydraulics(rec, known, ls);
  const double aw = res.hydraulics.area_m2;

  const std::size_t n = rec.block_len;
  SpectralAccumulator fa(n, rec.dt_s), ua(n, rec.dt_s);
  {
    // The blocks' transforms on two lanes (two_lanes.hpp); the sums in block order here, as
    // add_block() would make them. The acceleration's transform serves both accumulators.
    struct Lane {
      explicit Lane(std::size_t len)
          : force(len), fft(len), f(fft.bins()), a(fft.bins()), u(fft.bins()) {}
      std::vector<double> force;
      signal::RealFft fft;
      std::vector<std::complex<double>> f, a, u;
    };
    Lane lanes[2] = {Lane(n), Lane(n)};
    for_each_block_two_lanes(
        rec.blocks,
        [&](int b, int lane) {
          Lane& l = lanes[lane];
          const std::size_t o = static_cast<std::size_t>(b) * n;
          for (std::size_t i = 0; i < n; ++i) {
            l.force[i] = aw * (rec.p1_pa[o + i] - rec.p2_pa[o + i]);
          }
          l.fft.forward(l.force.data(), l.f.data());
          l.fft.forward(rec.a_m_s2.data() + o, l.a.data());
          l.fft.forward(rec.u_v.data() + o, l.u.data());
        },
        [&](int /*b*/, int lane) {
          const Lane& l = lanes[lane];
          fa.add_spectra(l.f.data(), l.a.data());
          ua.add_spectra(l.u.data(), l.a.data());
        });
  }
  const CrossSpectra sfa = fa.result(), sua = ua.result();
  const double df = sfa.df_hz;
  const std::size_t bins = std::min(
      sfa.gxx.size(), static_cast<std::size_t>(std::ceil(1.25 * settings.band_hi_hz / df)) + 1);

  // Noise floor (issue 19): measured at rest when the record has it, else the sensor chain's.
  IdentificationQuality& q = res.quality;
  q.band_lo_hz = settings.band_lo_hz;
  q.band_hi_hz = settings.band_hi_hz;
  q.noise_floor = measure_noise_floor(rec.rest, rec.dt_s, aw);
  // Hv's noise ratio is read far above the band (5 x band_hi_hz, 500 Hz by default), where the
  // table's motion under the valve's own noise has died out (see rest_noise_spectra).
  const double ratio_from_hz = 5.0 * settings.band_hi_hz;
  const NoiseSpectra noise =
      rec.rest.size() >= 64
          ? rest_noise_spectra(rec.rest, rec.dt_s, aw, n, sfa.gxx.size(),
                               ratio_from_hz < 0.4 / rec.dt_s ? ratio_from_hz : 0.0)
          : declared_noise_spectra(known.sensors, aw, n, sfa.gxx.size());
  const std::vector<double> coh = coherence(sfa);
  fill_bands(q, sfa, sua, noise, coh, n, settings.duty_cycle);
  Estimator est = settings.estimator;
  if (est == Estimator::kAuto) {
    est = choose_estimator(q, settings, noise.measured, q.estimator_reason);
  } else {
    q.estimator_reason = std::string(name(est)) + ", as requested";
  }
  q.estimator_used = est;

  std::vector<std::complex<double>> af;
  if (est == Estimator::kH2) {
    af = h2(sfa);
  } else if (est == Estimator::kHv) {
    // kappa = Nyy/Nxx of the sensors alone, from the rest record above 5 x band_hi_hz; if that
    // band is not available, over the band from the noise floor; the sensor chain's (the same
    // electrical noise on every channel: g_acc^2 / (2 Aw^2 g_press^2)) when the noise was not
    // measured or reads as zero on either channel.
    double nyy = 0.0, nxx = 0.0;
    for (std::size_t k = 1; k < bins; ++k) {
      const double f = static_cast<double>(k) * df;
      if (f < settings.band_lo_hz || f > settings.band_hi_hz) continue;
      nyy += noise.accel[k];
      nxx += noise.force[k];
    }
    const auto& sc = known.sensors;
    double kappa = (sc.accel_gain_m_s2_v * sc.accel_gain_m_s2_v) /
                   (2.0 * aw * aw * sc.pressure_gain_pa_v * sc.pressure_gain_pa_v);
    const bool from_floor = noise.measured && nxx > 0.0 && nyy > 0.0;
    const char* source = "the sensor chain";
    if (noise.sensor_ratio > 0.0) {
      kappa = noise.sensor_ratio;
      source = "the noise floor above 5 x band_hi_hz (the sensors alone)";
    } else if (from_floor) {
      kappa = nyy / nxx;
      source = "the noise floor in band";
    }
    q.estimator_reason +=
        "; Hv noise ratio Nyy/Nxx = " + fmt(kappa) + " (m/s^2)^2/N^2 from " + source;
    q.hv_kappa = kappa;
    af = hv(sfa, kappa);
  } else {
    af = h1(sfa);
  }

  FrequencyResponse& r = res.response;
  r = truncate_response(af, coh, df, bins);
  r.frf.resize(bins);
  for (std::size_t k = 0; k < bins; ++k) {
    const double w = 2.0 * std::numbers::pi * r.freq_hz[k];
    r.frf[k] = k == 0 ? std::complex<double>(0.0) : r.af[k] / std::complex<double>(0.0, w);
  }
  r.inv = regularised_inverse(r.freq_hz, r.frf, r.coherence, settings.band_lo_hz,
                              settings.band_hi_hz, settings.coherence_floor);

  FrequencyResponse& v = res.voltage_response;
  v = truncate_response(h1(sua), coherence(sua), df, bins);
  v.frf = v.af;
  v.inv = regularised_inverse(v.freq_hz, v.af, v.coherence, settings.band_lo_hz,
                              settings.band_hi_hz, settings.coherence_floor);

  q.excitation = settings.excitation;
  {
    double peak = 0.0, ss = 0.0;
    std::size_t on = 0;
    const auto excited =
        static_cast<std::size_t>(std::llround(settings.duty_cycle * static_cast<double>(n)));
    for (std::size_t i = 0; i < rec.u_v.size(); ++i) {
      peak = std::max(peak, std::abs(rec.u_v[i]));
      if (i % n < excited) {
        ss += rec.u_v[i] * rec.u_v[i];
        ++on;
      }
    }
    q.excitation_peak_v = peak;
    q.excitation_rms_v = on > 0 ? std::sqrt(ss / static_cast<double>(on)) : 0.0;
  }
  q.min_coherence_in_band = 1.0;
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 1; k < bins; ++k) {
    const double f = r.freq_hz[k];
    if (f < settings.band_lo_hz || f > settings.band_hi_hz) continue;
    q.min_coherence_in_band = std::min(q.min_coherence_in_band, r.coherence[k]);
    sum += r.coherence[k];
    ++count;
    if (r.coherence[k] < settings.coherence_floor) ++q.low_coherence_bins;
  }
  q.mean_coherence_in_band = count > 0 ? sum / count : 0.0;
  if (count == 0) q.min_coherence_in_band = 0.0;
  return res;
}

IdentificationRecord record_identification(io::Plant& plant,
                                           const IdentificationSettings& settings) {
  const double dt = plant.dt_s();
  validate(settings, dt);
  const std::size_t n = block_samples(settings, dt);
  IdentificationRecord rec;
  rec.allocate(settings.blocks, n, dt);
  plant.reset();
  const std::size_t nr = rest_samples(settings, dt);
  for (auto* v :
       {&rec.rest.a_m_s2, &rec.rest.p1_pa, &rec.rest.p2_pa, &rec.rest.x_m, &rec.rest.spool_m}) {
    v->resize(nr);
  }
  for (std::size_t i = 0; i < nr; ++i) {
    const io::Measurements m = plant.read();
    plant.write(0.0);
    rec.rest.a_m_s2[i] = m.a_m_s2;
    rec.rest.p1_pa[i] = m.p1_pa;
    rec.rest.p2_pa[i] = m.p2_pa;
    rec.rest.x_m[i] = m.x_m;
    rec.rest.spool_m[i] = m.spool_m;
    plant.advance();
  }
  // Each block's excitation is drawn on a second core while the plant plays the one before.
  std::vector<double> lanes[2];
  std::size_t idx = 0;
  for_each_block_two_lanes(
      settings.blocks, [&](int b, int lane) { lanes[lane] = excitation_block(settings, dt, b); },
      [&](int /*b*/, int lane) {
        const std::vector<double>& u = lanes[lane];
        for (std::size_t i = 0; i < n; ++i, ++idx) {
          const io::Measurements m = plant.read();
          plant.write(u[i]);
          rec.store(idx, u[i], m);
          plant.advance();
        }
      });
  return rec;
}

IdentificationResult identify(io::Plant& plant, const IdentificationSettings& settings,
                              const plant::PlantParams& known, const HydraulicLsOptions& ls) {
  const IdentificationRecord rec = record_identification(plant, settings);
  return identify_from_record(rec, settings, known, ls);
}

}  // namespace shakelab::sysid

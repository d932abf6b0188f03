#include "engine/sysid/identification.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/sysid/excitation.hpp"
#include "engine/sysid/spectral.hpp"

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
  std::vector<double> force(n);
  for (int b = 0; b < rec.blocks; ++b) {
    const std::size_t o = static_cast<std::size_t>(b) * n;
    for (std::size_t i = 0; i < n; ++i) force[i] = aw * (rec.p1_pa[o + i] - rec.p2_pa[o + i]);
    fa.add_block(force.data(), rec.a_m_s2.data() + o);
    ua.add_block(rec.u_v.data() + o, rec.a_m_s2.data() + o);
  }
  const CrossSpectra sfa = fa.result(), sua = ua.result();
  std::vector<std::complex<double>> af;
  switch (settings.estimator) {
    case Estimator::kH1:
      af = h1(sfa);
      break;
    case Estimator::kH2:
      af = h2(sfa);
      break;
    case Estimator::kHv: {
      const auto& s = known.sensors;
      const double kappa = (s.accel_gain_m_s2_v * s.accel_gain_m_s2_v) /
                           (2.0 * aw * aw * s.pressure_gain_pa_v * s.pressure_gain_pa_v);
      af = hv(sfa, kappa);
      break;
    }
  }
  const double df = sfa.df_hz;
  const std::size_t bins = std::min(
      sfa.gxx.size(), static_cast<std::size_t>(std::ceil(1.25 * settings.band_hi_hz / df)) + 1);

  FrequencyResponse& r = res.response;
  r = truncate_response(af, coherence(sfa), df, bins);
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

  IdentificationQuality& q = res.quality;
  q.band_lo_hz = settings.band_lo_hz;
  q.band_hi_hz = settings.band_hi_hz;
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
  std::size_t idx = 0;
  for (int b = 0; b < settings.blocks; ++b) {
    const std::vector<double> u = excitation_block(settings, dt, b);
    for (std::size_t i = 0; i < n; ++i, ++idx) {
      const io::Measurements m = plant.read();
      plant.write(u[i]);
      rec.store(idx, u[i], m);
      plant.advance();
    }
  }
  return rec;
}

IdentificationResult identify(io::Plant& plant, const IdentificationSettings& settings,
                              const plant::PlantParams& known, const HydraulicLsOptions& ls) {
  const IdentificationRecord rec = record_identification(plant, settings);
  return identify_from_record(rec, settings, known, ls);
}

}  // namespace shakelab::sysid

#include "engine/jobs/acceptance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/signal/psd.hpp"
#include "engine/signal/reference.hpp"
#include "engine/signal/response_spectrum.hpp"

namespace shakelab::jobs {
namespace {

// Log-log interpolation of a positive shape at f (f inside the shape's range).
double loglog(const std::vector<double>& fs, const std::vector<double>& ys, double f) {
  auto it = std::upper_bound(fs.begin(), fs.end(), f);
  if (it == fs.begin()) return ys.front();
  if (it == fs.end()) return ys.back();
  const auto i = static_cast<std::size_t>(it - fs.begin());
  const double t = std::log(f / fs[i - 1]) / std::log(fs[i] / fs[i - 1]);
  return std::exp(std::log(ys[i - 1]) + t * (std::log(ys[i]) - std::log(ys[i - 1])));
}

}  // namespace

ResponseSpectrumResult check_response_spectrum(std::span<const double> measured,
                                               std::span<const double> reference, double dt_s,
                                               const ResponseSpectrumCriterion& c) {
  if (!(c.band_lo_hz > 0.0 && c.band_hi_hz > c.band_lo_hz) || c.points < 2) {
    std::ostringstream os;
    os << "response spectrum: band " << c.band_lo_hz << ".." << c.band_hi_hz << " Hz, " << c.points
       << " points";
    throw std::invalid_argument(os.str());
  }
  const bool shape = !c.required_freq_hz.empty();
  if (shape && (c.required_freq_hz.size() != c.required_accel_m_s2.size() ||
                c.required_freq_hz.front() > c.band_lo_hz * (1 + 1e-9) ||
                c.required_freq_hz.back() < c.band_hi_hz * (1 - 1e-9))) {
    throw std::invalid_argument("response spectrum: the required shape must cover the band");
  }
  ResponseSpectrumResult r;
  r.freq_hz = signal::log_frequency_grid(c.band_lo_hz, c.band_hi_hz, c.points);
  // 20 samples per period of the highest line is plenty for the exact recursion.
  const double use_dt = std::max(dt_s, 1.0 / (20.0 * c.band_hi_hz));
  auto at = [&](std::span<const double> x) {
    std::vector<double> v(x.begin(), x.end());
    return use_dt > dt_s * (1 + 1e-12) && v.size() > 2 ? signal::resample_record(v, dt_s, use_dt)
                                                       : v;
  };
  r.achieved = signal::pseudo_accel_spectrum(at(measured), use_dt, r.freq_hz, c.damping_ratio);
  if (shape) {
    r.required.resize(r.freq_hz.size());
    for (std::size_t i = 0; i < r.freq_hz.size(); ++i)
      r.required[i] = loglog(c.required_freq_hz, c.required_accel_m_s2, r.freq_hz[i]);
  } else {
    r.required = signal::pseudo_accel_spectrum(at(reference), use_dt, r.freq_hz, c.damping_ratio);
  }
  r.ratio_min = 1e300;
  r.ratio_max = 0.0;
  for (std::size_t i = 0; i < r.freq_hz.size(); ++i) {
    const double q = r.required[i] > 0.0 ? r.achieved[i] / r.required[i] : 0.0;
    r.ratio_min = std::min(r.ratio_min, q);
    r.ratio_max = std::max(r.ratio_max, q);
  }
  r.passed = r.ratio_min >= 1.0 + c.lower_tolerance && r.ratio_max <= 1.0 + c.upper_tolerance;
  return r;
}

PsdResult check_psd(std::span<const double> measured, std::span<const double> reference,
                    double dt_s, const PsdCriterion& c) {
  const signal::Psd pm = signal::welch_psd(measured, dt_s, c.resolution_hz);
  const signal::Psd pr = signal::welch_psd(reference, dt_s, c.resolution_hz);
  PsdResult r;
  double worst = -1.0;
  for (std::size_t k = 1; k < pm.density.size(); ++k) {
    const double f = pm.freq_hz[k];
    if (f < c.band_lo_hz || f > c.band_hi_hz) continue;
    r.freq_hz.push_back(f);
    r.reference.push_back(pr.density[k]);
    r.measured.push_back(pm.density[k]);
    const double db = pr.density[k] > 0.0 && pm.density[k] > 0.0
                          ? 10.0 * std::log10(pm.density[k] / pr.density[k])
                          : (pm.density[k] == pr.density[k] ? 0.0 : 1e300);
    if (std::fabs(db) > worst) {
      worst = std::fabs(db);
      r.worst_db = db;
      r.worst_freq_hz = f;
    }
  }
  if (r.freq_hz.empty()) {
    std::ostringstream os;
    os << "psd: no line of " << pm.df_hz << " Hz spacing in " << c.band_lo_hz << ".."
       << c.band_hi_hz << " Hz";
    throw std::invalid_argument(os.str());
  }
  r.passed = std::fabs(r.worst_db) <= c.tolerance_db;
  return r;
}

}  // namespace shakelab::jobs

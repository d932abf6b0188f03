#include "engine/jobs/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "engine/control/drive.hpp"
#include "engine/control/drive_refinement.hpp"
#include "engine/control/feedback_linearization.hpp"
#include "engine/control/low_frequency_if.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/fft.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::jobs {
namespace {

// The reference's histories at unit level; everything but the FL terms scales linearly.
struct Unit {
  std::vector<double> x, v, dp, force;
};

struct Worst {
  double peak = 0.0, ratio = 0.0, limit = 0.0, at = 0.0;
  bool no_capacity = false;  ///< the worst instant had no capacity at all (ratio infinite)
  void offer(double value, double lim, double t) {
    // No capacity left (a chamber at supply or return pressure) is an infinite ratio: the
    // margin is -inf, reported as null with the reason (never a made-up large number).
    const double r = lim > 0.0      ? std::fabs(value) / lim
                     : value != 0.0 ? std::numeric_limits<double>::infinity()
                                    : 0.0;
    if (r > ratio) {
      ratio = r;
      at = t;
      limit = std::max(lim, 0.0);
      no_capacity = std::isinf(r);
    }
    peak = std::max(peak, std::fabs(value));
  }
};

std::vector<PredictedQuantity> evaluate(const Unit& u, double scale, double dt,
                                        const control::FlParams& fp, const PredictionLimits& lim) {
  const double pm = 0.5 * (fp.supply_pressure_pa + fp.return_pressure_pa);
  const double y_max = fp.spool_gain_m_v * fp.valve_limit_v;
  const double f_max = fp.area_m2 * (fp.supply_pressure_pa - fp.return_pressure_pa);
  Worst wx, wv, wq, wf, wu;
  double p_hi = pm, p_lo = pm, t_hi = 0, t_lo = 0, y_prev = 0.0;
  for (std::size_t i = 0; i < u.x.size(); ++i) {
    const double t = static_cast<double>(i) * dt;
    const double x = scale * u.x[i], v = scale * u.v[i], dp = scale * u.dp[i];
    const double force = scale * u.force[i];
    const double p1 = pm + 0.5 * force / fp.area_m2, p2 = pm - 0.5 * force / fp.area_m2;
    wx.offer(x, lim.interlocks.stroke_limit_m, t);
    wv.offer(v, lim.interlocks.velocity_limit_m_s, t);
    wf.offer(force, f_max, t);
    if (p1 > p_hi || p2 > p_hi) p_hi = std::max(p1, p2), t_hi = t;
    if (p1 < p_lo || p2 < p_lo) p_lo = std::min(p1, p2), t_lo = t;
    // Eq 19 at the predicted state, on the branch its own sign selects.
    double y = control::fl_spool_demand(fp, control::fl_terms(fp, true, x, v, p1, p2), dp);
    if (y < 0.0) y = control::fl_spool_demand(fp, control::fl_terms(fp, false, x, v, p1, p2), dp);
    const double cmd = (fp.spool_time_constant_s * (y - y_prev) / dt + y) / fp.spool_gain_m_v;
    y_prev = y;
    wu.offer(cmd, fp.valve_limit_v, t);
    // Continuity of chamber 1 (Eq 4): the valve must pass the piston's swept flow plus the
    // compression flow; its capacity at this instant is the full opening at this pressure.
    const double q = fp.area_m2 * v + (fp.chamber_volume_m3 + fp.area_m2 * x) / fp.bulk_modulus_pa *
                                          (0.5 * dp / fp.area_m2);
    const double drop = q >= 0.0 ? fp.supply_pressure_pa - p1 : p1 - fp.return_pressure_pa;
    wq.offer(q, fp.flow_gain * y_max * std::sqrt(std::max(0.0, drop)), t);
  }
  auto make = [](const char* name, const char* unit, const Worst& w) {
    PredictedQuantity q{name, unit, w.peak, w.limit, 1.0 - w.ratio, w.at, {}};
    if (w.no_capacity) {
      char why[160];
      std::snprintf(why, sizeof why,
                    "no capacity left at t = %.4g s: the predicted chamber pressure reaches the "
                    "supply or return pressure, so the valve can pass no flow there",
                    w.at);
      q.reason = why;
    }
    return q;
  };
  std::vector<PredictedQuantity> q = {make("displacement", "m", wx), make("velocity", "m/s", wv),
                                      make("flow", "m^3/s", wq), make("force", "N", wf),
                                      make("valve_command", "V", wu)};
  q.push_back({"pressure_high", "Pa", p_hi, lim.interlocks.pressure_max_pa,
               (lim.interlocks.pressure_max_pa - p_hi) / (lim.interlocks.pressure_max_pa - pm),
               t_hi, {}});
  q.push_back({"pressure_low", "Pa", p_lo, lim.interlocks.pressure_min_pa,
               (p_lo - lim.interlocks.pressure_min_pa) / (pm - lim.interlocks.pressure_min_pa),
               t_lo, {}});
  return q;
}

bool all_fit(const std::vector<PredictedQuantity>& q) {
  return std::all_of(q.begin(), q.end(), [](const auto& x) { return x.margin >= 0.0; });
}

// Bendat & Piersol's random error of an FRF magnitude from n averages at coherence g2.
double frf_random_error(double g2, int n) {
  g2 = std::clamp(g2, 1e-3, 0.9999);
  return std::sqrt((1.0 - g2) / (2.0 * std::max(1, n) * g2));
}

// The TVC loop gain L(f) as the prediction uses it (the loop model of control/drive_refinement,
// Eqs 19-21 closed on a). Identified lines are trusted only where the identification resolves
// the FRF: up to kJoin of the top of its excitation band. Above, its coherence falls (0.57 at
// 100 Hz with noise), the FRF is no longer the table's, and extrapolating L from that noisy
// line put a spurious peak of |L/(1+L)| in the noise integral (4.8 % predicted against 1.8 %
// true for El Centro). There the table is a rigid mass (the storeys have decoupled far above
// their modes): L = C_sp F1 K(jw) e^{-1.5 jw dt} / (jw M_hf), with M_hf the moving mass the
// identified FRF shows just below the join.
class LoopGain {
 public:
  static constexpr double kJoin = 0.8;

  LoopGain(const sysid::FrequencyResponse& model, const sysid::FrequencyResponse& identified,
           const control::LoopModel& loop, double band_hi_hz)
      : model_(model), loop_(loop), l_(control::tvc_loop_gain(model, loop)) {
    join_hz_ = std::min(kJoin * band_hi_hz, model.freq_hz.empty() ? 0.0 : model.freq_hz.back());
    std::vector<double> masses;
    for (std::size_t i = 0; i < identified.freq_hz.size(); ++i) {
      const double f = identified.freq_hz[i];
      if (f < 0.5 * join_hz_ || f > join_hz_ || identified.coherence[i] < 0.9) continue;
      masses.push_back(1.0 / std::abs(identified.frf[i] * (2.0 * std::numbers::pi * f)));
    }
    if (!masses.empty()) {
      std::nth_element(masses.begin(), masses.begin() + masses.size() / 2, masses.end());
      mass_hf_kg_ = masses[masses.size() / 2];
    } else {  // nothing resolved up there: continue the last trusted line
      const std::size_t k = line_at(join_hz_);
      mass_hf_kg_ = 1.0 / std::abs(model.frf[k] * (2.0 * std::numbers::pi * model.freq_hz[k]));
    }
  }

  [[nodiscard]] double join_hz() const { return join_hz_; }
  [[nodiscard]] double mass_hf_kg() const { return mass_hf_kg_; }

  /// L at f: the identified lines (linearly interpolated) up to the join, the mass line above.
  [[nodiscard]] std::complex<double> at(double f) const {
    if (f > join_hz_) return mass_line(f);
    const double df = model_.df_hz();
    const double x = (f - model_.freq_hz.front()) / df;
    if (x <= 0.0) return l_.front();
    const auto k = static_cast<std::size_t>(x);
    if (k + 1 >= l_.size()) return l_.back();
    const double u = x - static_cast<double>(k);
    return (1.0 - u) * l_[k] + u * l_[k + 1];
  }

 private:
  [[nodiscard]] std::size_t line_at(double f) const {
    const double df = model_.df_hz();
    const auto k = static_cast<std::size_t>(std::max(0.0, (f - model_.freq_hz.front()) / df));
    return std::min(k, model_.freq_hz.size() - 1);
  }
  [[nodiscard]] std::complex<double> mass_line(double f) const {
    const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f);
    const auto& g = loop_.gains;
    const std::complex<double> k = g.ka + g.kv / s + g.kd / (s * s);
    return loop_.spool_gain_m_v * loop_.force_rate_gain_n_s_m * k *
           std::exp(-1.5 * s * loop_.dt_s) / (s * mass_hf_kg_);
  }

  const sysid::FrequencyResponse& model_;
  control::LoopModel loop_;
  std::vector<std::complex<double>> l_;
  double join_hz_ = 0.0;
  double mass_hf_kg_ = 0.0;
};

// The relative random error of the IF the drive is computed from, per line: Bendat's from the
// identification's coherence inside its band; below the low-frequency blend the rigid-mass
// model replaces the lines (control/low_frequency_if), and its error is that of a fit over the
// fit band's lines, 1/sqrt(sum 1/eps_i^2).
std::vector<double> if_random_error(const sysid::IdentificationResult& ident) {
  const auto& r = ident.response;
  const control::LowFrequencyOptions lf;
  const int n = ident.settings.blocks;
  double inv2 = 0.0;
  for (std::size_t i = 0; i < r.freq_hz.size(); ++i) {
    if (r.freq_hz[i] >= lf.fit_lo_hz && r.freq_hz[i] <= lf.fit_hi_hz)
      inv2 += 1.0 / std::pow(frf_random_error(r.coherence[i], n), 2);
  }
  const double fit = inv2 > 0.0 ? 1.0 / std::sqrt(inv2) : 1.0;
  std::vector<double> eps(r.freq_hz.size());
  for (std::size_t i = 0; i < eps.size(); ++i)
    eps[i] = r.freq_hz[i] < lf.blend_lo_hz ? fit : frf_random_error(r.coherence[i], n);
  return eps;
}

// Expected rms of a_ref - a_true (Section 3's loop: FL makes the actuator a force-rate source,
// the drive IF x a_ref, the TVC closes on the measured a):
//  - the drive's error through the TVC's sensitivity S = 1/(1 + L): per line S eps A, with eps
//    the IF's relative random error inside the identification band and 1 above it (the IF is
//    zero there, so the TVC alone tracks);
//  - the accelerometer's noise, which the table follows through T = L/(1 + L): its one-sided
//    density 2 sigma^2 dt times |T|^2, integrated to the control rate's Nyquist frequency.
double predicted_error(const std::vector<double>& a, double dt,
                       const sysid::IdentificationResult& ident,
                       const sysid::FrequencyResponse& model, const KnownPlant& known,
                       const PredictionLimits& lim, const control::TvcGains& gains) {
  const auto loop =
      control::LoopModel::from(ident.hydraulics, known.chamber_volume_m3, known.supply_pressure_pa,
                               known.return_pressure_pa, gains, dt);
  const LoopGain l(model, ident.response, loop, ident.settings.band_hi_hz);
  const auto eps_line = if_random_error(ident);
  const std::size_t nfft = signal::next_fast_size(a.size());
  const double df = 1.0 / (static_cast<double>(nfft) * dt);
  signal::RealFft fft(nfft);
  std::vector<double> buf(nfft, 0.0);
  std::copy(a.begin(), a.end(), buf.begin());
  std::vector<std::complex<double>> A(fft.bins());
  fft.forward(buf.data(), A.data());
  const auto& r = ident.response;
  const double rdf = r.df_hz();
  double e2 = 0.0;
  for (std::size_t k = 1; k < A.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    const auto line = static_cast<std::size_t>(
        std::clamp(std::round((f - r.freq_hz.front()) / rdf), 0.0, double(r.freq_hz.size() - 1)));
    const double eps = f <= ident.settings.band_hi_hz ? eps_line[line] : 1.0;
    const double s = std::abs(1.0 / (1.0 + l.at(f)));
    e2 += 2.0 * std::norm(A[k]) * (s * eps) * (s * eps);
  }
  e2 /= static_cast<double>(nfft) * static_cast<double>(a.size());
  if (lim.accel_noise_rms_m_s2 > 0.0) {
    const double density = 2.0 * lim.accel_noise_rms_m_s2 * lim.accel_noise_rms_m_s2 * dt;
    auto t2 = [&](double f) { return std::norm(l.at(f) / (1.0 + l.at(f))); };
    double n2 = 0.0;
    for (double f = rdf; f < l.join_hz(); f += rdf) n2 += t2(f) * density * rdf;
    for (double f = l.join_hz(); f < 0.5 / dt; f *= 1.01) n2 += t2(f) * density * 0.01 * f;
    e2 += n2;
  }
  return std::sqrt(e2);
}

}  // namespace

Prediction predict_run(const std::vector<double>& a, const sysid::IdentificationResult& ident,
                       const KnownPlant& known, const PredictionLimits& lim,
                       const control::TvcGains& gains) {
  if (a.size() < 16) throw std::invalid_argument("predict_run: the reference is too short");
  if (ident.response.freq_hz.empty())
    throw std::invalid_argument("predict_run: the identification has no force response");
  const double dt = known.dt_s;
  const auto model = control::extend_low_frequency(ident.response);
  Unit u;
  u.dp = control::fl_drive(a, dt, model, control::DriveConvolution::kLinear);
  auto motion = signal::integrate_from_rest(a, dt);
  u.x = std::move(motion.displacement);
  u.v = std::move(motion.velocity);
  // The pressure force from rest: the running integral of its rate.
  u.force.assign(a.size(), 0.0);
  for (std::size_t i = 1; i < a.size(); ++i)
    u.force[i] = u.force[i - 1] + 0.5 * (u.dp[i - 1] + u.dp[i]) * dt;
  const auto fp = control::FlParams::from_estimate(ident.hydraulics, known.chamber_volume_m3,
                                                   known.supply_pressure_pa,
                                                   known.return_pressure_pa, known.valve_limit_v);
  Prediction p;
  p.quantities = evaluate(u, 1.0, dt, fp, lim);
  p.feasible = all_fit(p.quantities);
  const auto worst =
      std::min_element(p.quantities.begin(), p.quantities.end(),
                       [](const auto& x, const auto& y) { return x.margin < y.margin; });
  p.limiting = worst->name;
  // Largest feasible level by bisection in dB (the FL terms make it mildly nonlinear).
  double lo = -40.0, hi = 12.0;
  if (all_fit(evaluate(u, std::pow(10.0, hi / 20.0), dt, fp, lim))) {
    p.max_feasible_level_db = hi;
  } else if (!all_fit(evaluate(u, std::pow(10.0, lo / 20.0), dt, fp, lim))) {
    p.max_feasible_level_db = lo;
  } else {
    while (hi - lo > 0.01) {
      const double mid = 0.5 * (lo + hi);
      (all_fit(evaluate(u, std::pow(10.0, mid / 20.0), dt, fp, lim)) ? lo : hi) = mid;
    }
    p.max_feasible_level_db = lo;
  }
  p.tracking_error_rms_m_s2 = predicted_error(a, dt, ident, model, known, lim, gains);
  const double r = signal::rms(a);
  p.tracking_error_rel = r > 0.0 ? p.tracking_error_rms_m_s2 / r : 0.0;
  return p;
}

}  // namespace shakelab::jobs

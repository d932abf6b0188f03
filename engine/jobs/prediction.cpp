#include "engine/jobs/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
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
  void offer(double value, double lim, double t) {
    // No capacity left (a chamber at supply or return pressure): a finite, very large ratio,
    // so the margin stays a number in JSON.
    const double r = lim > 0.0 ? std::min(std::fabs(value) / lim, 1e6) : (value != 0.0 ? 1e6 : 0.0);
    if (r > ratio) {
      ratio = r;
      at = t;
      limit = lim;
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
    return PredictedQuantity{name, unit, w.peak, w.limit, 1.0 - w.ratio, w.at};
  };
  std::vector<PredictedQuantity> q = {make("displacement", "m", wx), make("velocity", "m/s", wv),
                                      make("flow", "m^3/s", wq), make("force", "N", wf),
                                      make("valve_command", "V", wu)};
  q.push_back({"pressure_high", "Pa", p_hi, lim.interlocks.pressure_max_pa,
               (lim.interlocks.pressure_max_pa - p_hi) / (lim.interlocks.pressure_max_pa - pm),
               t_hi});
  q.push_back({"pressure_low", "Pa", p_lo, lim.interlocks.pressure_min_pa,
               (p_lo - lim.interlocks.pressure_min_pa) / (pm - lim.interlocks.pressure_min_pa),
               t_lo});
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

double predicted_error(const std::vector<double>& a, double dt,
                       const sysid::IdentificationResult& ident,
                       const sysid::FrequencyResponse& model, const KnownPlant& known,
                       const PredictionLimits& lim, const control::TvcGains& gains) {
  const auto loop =
      control::LoopModel::from(ident.hydraulics, known.chamber_volume_m3, known.supply_pressure_pa,
                               known.return_pressure_pa, gains, dt);
  const auto l = control::tvc_loop_gain(model, loop);
  const std::size_t nfft = signal::next_fast_size(a.size());
  const double df = 1.0 / (static_cast<double>(nfft) * dt);
  signal::RealFft fft(nfft);
  std::vector<double> buf(nfft, 0.0);
  std::copy(a.begin(), a.end(), buf.begin());
  std::vector<std::complex<double>> A(fft.bins());
  fft.forward(buf.data(), A.data());
  const auto s_grid = control::interpolate_response(
      model.freq_hz,
      [&] {
        std::vector<std::complex<double>> s(l.size());
        for (std::size_t i = 0; i < l.size(); ++i) s[i] = 1.0 / (1.0 + l[i]);
        return s;
      }(),
      fft.bins(), df);
  const double f_top = model.freq_hz.empty() ? 0.0 : model.freq_hz.back();
  double e2 = 0.0;
  std::size_t j = 0;
  for (std::size_t k = 1; k < A.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    while (j + 1 < model.freq_hz.size() && model.freq_hz[j + 1] < f) ++j;
    // Above the identified band the drive is zero and the TVC alone tracks (S ~ 1 there).
    const double eps =
        f <= f_top ? frf_random_error(ident.response.coherence[j], ident.settings.blocks) : 1.0;
    const double s = f <= f_top ? std::abs(s_grid[k]) : 1.0;
    e2 += 2.0 * std::norm(A[k]) * (s * eps) * (s * eps);
  }
  e2 /= static_cast<double>(nfft) * static_cast<double>(a.size());
  // Accelerometer noise through T = L/(1+L): on the identified lines, then a mass line
  // (|FRF| ~ 1/f) from the top of the band to the control rate's Nyquist frequency.
  if (lim.accel_noise_rms_m_s2 > 0.0 && !l.empty()) {
    const double density = 2.0 * lim.accel_noise_rms_m_s2 * lim.accel_noise_rms_m_s2 * dt;
    const double dfm = model.df_hz();
    double n2 = 0.0;
    for (const auto& li : l) n2 += std::norm(li / (1.0 + li)) * density * dfm;
    const std::complex<double> l_top = l.back();
    const double nyq = 0.5 / dt;
    for (double f = f_top; f < nyq; f *= 1.01) {
      const std::complex<double> j1(0.0, 1.0);
      const double w = 2.0 * std::numbers::pi * f, w0 = 2.0 * std::numbers::pi * f_top;
      const std::complex<double> k0 =
          gains.ka + gains.kv / (j1 * w0) + gains.kd / (j1 * j1 * w0 * w0);
      const std::complex<double> k1 = gains.ka + gains.kv / (j1 * w) + gains.kd / (j1 * j1 * w * w);
      const std::complex<double> li =
          l_top * (f_top / f) * (k1 / k0) * std::exp(-1.5 * j1 * (w - w0) * dt);
      n2 += std::norm(li / (1.0 + li)) * density * f * 0.01;
    }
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

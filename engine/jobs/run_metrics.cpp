#include "engine/jobs/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "engine/signal/fft.hpp"
#include "engine/signal/integration.hpp"

namespace shakelab::jobs {

namespace {

// Velocity over the first n samples of the measured (or true) acceleration by drift-free
// band-limited integration: the difference of a noisy displacement would be dominated by
// sensor noise. Empty for fewer than 16 samples.
std::vector<double> velocity_of(const std::vector<double>& a, std::size_t n, double dt_s) {
  if (n < 16 || a.size() < n) return {};
  const std::vector<double> head(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n));
  return signal::integrate_band_limited(head, dt_s, 0.2, std::min(200.0, 0.45 / dt_s)).velocity;
}

// Peak |v| over [from, to) of the finite samples; NaN when none is finite (a lost sensor).
double peak_abs(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double p = 0.0;
  bool any = false;
  for (std::size_t i = from; i < to && i < v.size(); ++i) {
    if (!std::isfinite(v[i])) continue;
    p = std::max(p, std::abs(v[i]));
    any = true;
  }
  return any || from >= to ? p : std::nan("");
}

double saturated_s(const rt::Job& job, std::size_t from, std::size_t to, double dt_s) {
  const auto& u = job.recording.u;
  const double lim = job.limits.valve_limit_v;
  std::size_t n = 0;
  for (std::size_t i = from; i < to && i < u.size(); ++i) n += std::abs(u[i]) >= lim ? 1 : 0;
  return static_cast<double>(n) * dt_s;
}

RecordMetrics record_from(const rt::Job& job, const std::vector<double>& v, double dt_s) {
  const auto& r = job.recording;
  const std::size_t n = r.samples;
  RecordMetrics m;
  m.duration_s = static_cast<double>(n) * dt_s;
  m.peak_accel_m_s2 = peak_abs(r.a, 0, n);
  if (r.a_true.size() >= n && n > 0) m.peak_accel_true_m_s2 = peak_abs(r.a_true, 0, n);
  m.peak_displacement_m = peak_abs(r.x, 0, n);
  m.peak_velocity_m_s = peak_abs(v, 0, n);
  m.valve_saturated_s = saturated_s(job, 0, n, dt_s);
  return m;
}

std::optional<StopMetrics> stop_from(const rt::Job& job, const std::vector<double>& v,
                                     double dt_s) {
  if (job.status != rt::JobStatus::kAborted) return std::nullopt;
  const auto& r = job.recording;
  const std::size_t n = r.samples;
  const std::size_t k0 = std::min(job.abort.at_sample, n);
  StopMetrics s;
  s.trip = job.abort.trip;
  s.started_s = job.abort.t_s;
  s.duration_s = static_cast<double>(n - k0) * dt_s;
  s.peak_accel_m_s2 = peak_abs(r.a, k0, n);
  const bool truth = r.a_true.size() >= n && n > 0;
  if (truth) s.peak_accel_true_m_s2 = peak_abs(r.a_true, k0, n);
  const bool has_ref = r.aref.size() >= n;
  double excess = 0.0, excess_true = 0.0;
  bool any = false;
  for (std::size_t i = k0; i < n; ++i) {
    const double ref = has_ref ? r.aref[i] : 0.0;
    if (std::isfinite(r.a[i])) {
      excess = std::max(excess, std::abs(r.a[i] - ref));
      any = true;
    }
    if (truth) excess_true = std::max(excess_true, std::abs(r.a_true[i] - ref));
  }
  s.peak_stop_accel_m_s2 = any || k0 >= n ? excess : std::nan("");
  if (truth) s.peak_stop_accel_true_m_s2 = excess_true;
  s.peak_velocity_m_s = peak_abs(v, k0, n);
  s.final_displacement_m = n > 0 ? r.x[n - 1] : 0.0;
  // From the cycle after the trip: the trip cycle's command is the tracking one.
  s.valve_saturated_s = saturated_s(job, k0 + 1, n, dt_s);
  s.planned_decel_m_s2 = job.abort.planned_decel_m_s2;
  s.fit = job.abort.fit;
  s.mode = job.abort.mode;
  s.above_limit =
      job.abort.fit == rt::StopFit::kAboveLimit || job.abort.fit == rt::StopFit::kCannotFit;
  s.settled = job.abort.settled;
  return s;
}

}  // namespace

RecordMetrics record_metrics(const rt::Job& job, double dt_s) {
  return record_from(job, velocity_of(job.recording.a, job.recording.samples, dt_s), dt_s);
}

std::optional<StopMetrics> stop_metrics(const rt::Job& job, double dt_s) {
  if (job.status != rt::JobStatus::kAborted) return std::nullopt;
  return stop_from(job, velocity_of(job.recording.a, job.recording.samples, dt_s), dt_s);
}

RunMetrics run_metrics(const rt::Job& job, double dt_s) {
  RunMetrics m;
  const auto& r = job.recording;
  const std::size_t n = std::min(job.samples_executed, r.samples);
  m.duration_s = static_cast<double>(n) * dt_s;
  const std::vector<double> v_all = velocity_of(r.a, r.samples, dt_s);
  m.record = record_from(job, v_all, dt_s);
  m.stop = stop_from(job, v_all, dt_s);
  if (n == 0) return m;
  double se = 0, sr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    se += r.err[i] * r.err[i];
    sr += r.aref[i] * r.aref[i];
    m.accel_error_peak_m_s2 = std::max(m.accel_error_peak_m_s2, std::abs(r.err[i]));
    m.peak_displacement_m = std::max(m.peak_displacement_m, std::abs(r.x[i]));
    m.peak_accel_m_s2 = std::max(m.peak_accel_m_s2, std::abs(r.a[i]));
    m.reference_peak_accel_m_s2 = std::max(m.reference_peak_accel_m_s2, std::abs(r.aref[i]));
  }
  m.accel_error_rms_m_s2 = std::sqrt(se / static_cast<double>(n));
  m.accel_error_rms_rel = sr > 0 ? std::sqrt(se / sr) : 0.0;
  m.accel_error_rms_given_m_s2 = m.accel_error_rms_m_s2;  // until add_given_reference_metrics
  if (r.a_true.size() >= n) {
    double st = 0;
    for (std::size_t i = 0; i < n; ++i) st += (r.aref[i] - r.a_true[i]) * (r.aref[i] - r.a_true[i]);
    m.accel_error_rms_true_m_s2 = std::sqrt(st / static_cast<double>(n));
  }

  m.peak_velocity_m_s = peak_abs(velocity_of(r.a, n, dt_s), 0, n);

  // Per-band RMS error by Parseval over the tracking phase.
  const std::size_t nfft = signal::next_fast_size(n);
  std::vector<double> e(nfft, 0.0);
  std::copy_n(r.err.begin(), n, e.begin());
  signal::RealFft fft(nfft);
  std::vector<std::complex<double>> E(fft.bins());
  fft.forward(e.data(), E.data());
  const double df = 1.0 / (static_cast<double>(nfft) * dt_s);
  const double edges[][2] = {{0, 1}, {1, 10}, {10, 40}, {40, 80}, {80, 200}};
  for (const auto& b : edges) {
    double p = 0;
    for (std::size_t k = 0; k < E.size(); ++k) {
      const double f = static_cast<double>(k) * df;
      if (f < b[0] || f >= b[1]) continue;
      const bool edge = (k == 0) || (nfft % 2 == 0 && k == E.size() - 1);
      p += (edge ? 1.0 : 2.0) * std::norm(E[k]);
    }
    // sum |e|^2 over n samples = (1/nfft) * sum over the full spectrum.
    m.bands.push_back(
        {b[0], b[1], std::sqrt(p / static_cast<double>(nfft) / static_cast<double>(n))});
  }
  return m;
}

}  // namespace shakelab::jobs

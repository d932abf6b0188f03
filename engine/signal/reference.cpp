#include "engine/signal/reference.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/signal/random.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::signal {
namespace {

template <typename... Args>
[[noreturn]] void fail(const char* where, Args&&... args) {
  std::ostringstream os;
  os << where << ": ";
  (os << ... << args);
  throw std::invalid_argument(os.str());
}

// Catmull-Rom evaluation of samples y (spacing h, start 0) at time t in [0, (n-1)h].
double catmull_rom(const std::vector<double>& y, double h, double t) {
  const std::size_t n = y.size();
  double s = t / h;
  auto i = static_cast<std::ptrdiff_t>(std::floor(s));
  i = std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(n) - 2);
  const double u = s - static_cast<double>(i);
  auto at = [&](std::ptrdiff_t k) {
    // Linear extrapolation beyond the ends keeps the end intervals exact on lines.
    if (k < 0) return 2.0 * y[0] - y[1];
    if (k >= static_cast<std::ptrdiff_t>(n)) return 2.0 * y[n - 1] - y[n - 2];
    return y[static_cast<std::size_t>(k)];
  };
  const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * u + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u * u +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * u * u * u);
}

}  // namespace

std::vector<double> band_limited_random(std::size_t n, double dt_s, double band_lo_hz,
                                        double band_hi_hz, std::uint64_t seed, SpectrumKind kind) {
  if (n < 2) fail("band_limited_random", "need at least 2 samples, got ", n);
  if (!(dt_s > 0.0)) fail("band_limited_random", "dt_s must be > 0, got ", dt_s);
  if (!(band_lo_hz >= 0.0 && band_hi_hz > band_lo_hz)) {
    fail("band_limited_random", "need 0 <= band_lo_hz < band_hi_hz, got ", band_lo_hz, " .. ",
         band_hi_hz);
  }
  const double df = 1.0 / (static_cast<double>(n) * dt_s);
  RealFft fft(n);
  std::vector<std::complex<double>> spec(fft.bins(), 0.0);
  Gaussian gauss(seed);
  std::size_t used = 0;
  for (std::size_t k = 1; k < spec.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    // Draw for every bin (in band or not) so a band change does not reshuffle the phases.
    const double a = gauss(), b = gauss();
    if (f < band_lo_hz || f > band_hi_hz) continue;
    if (n % 2 == 0 && k == n / 2) continue;  // Nyquist bin carries no phase
    if (kind == SpectrumKind::kRandomPhase) {
      const double ph = std::atan2(b, a);  // uniform phase from an isotropic gaussian pair
      spec[k] = std::polar(1.0, ph);
    } else {
      spec[k] = {a, b};
    }
    ++used;
  }
  if (used == 0) {
    fail("band_limited_random", "band ", band_lo_hz, " .. ", band_hi_hz,
         " Hz holds no frequency bin (df = ", df, " Hz)");
  }
  std::vector<double> x = fft.inverse(spec);
  const double r = rms(x);
  for (double& v : x) v /= r;
  return x;
}

std::vector<double> random_reference(const RandomReferenceSpec& spec) {
  if (!(spec.duration_s > 0.0) || !(spec.dt_s > 0.0)) {
    fail("random_reference", "duration_s and dt_s must be > 0, got ", spec.duration_s, ", ",
         spec.dt_s);
  }
  if (!(spec.target > 0.0)) fail("random_reference", "target must be > 0, got ", spec.target);
  if (spec.band_hi_hz > 0.5 / spec.dt_s) {
    fail("random_reference", "band_hi_hz ", spec.band_hi_hz, " above Nyquist ", 0.5 / spec.dt_s);
  }
  const auto n = static_cast<std::size_t>(std::llround(spec.duration_s / spec.dt_s));
  std::vector<double> x =
      band_limited_random(n, spec.dt_s, spec.band_lo_hz, spec.band_hi_hz, spec.seed, spec.spectrum);
  const std::vector<double> w = make_window(n, spec.window);
  for (std::size_t i = 0; i < n; ++i) x[i] *= w[i];
  const double now = spec.scale == ScaleKind::kPeak ? peak_abs(x) : rms(x);
  const double g = spec.target / now;
  for (double& v : x) v *= g;
  return x;
}

std::vector<double> random_reference(double band_lo_hz, double band_hi_hz, double duration_s,
                                     double dt_s, std::uint64_t seed, WindowSpec window,
                                     double peak) {
  RandomReferenceSpec s;
  s.band_lo_hz = band_lo_hz;
  s.band_hi_hz = band_hi_hz;
  s.duration_s = duration_s;
  s.dt_s = dt_s;
  s.seed = seed;
  s.window = window;
  s.scale = ScaleKind::kPeak;
  s.target = peak;
  return random_reference(s);
}

std::vector<double> sine_sweep(double f0_hz, double f1_hz, double duration_s, double amplitude,
                               double dt_s, SweepKind kind, double taper_s) {
  if (!(f0_hz > 0.0 && f1_hz > 0.0))
    fail("sine_sweep", "frequencies must be > 0, got ", f0_hz, ", ", f1_hz);
  if (!(dt_s > 0.0) || !(duration_s > 0.0)) {
    fail("sine_sweep", "duration_s and dt_s must be > 0, got ", duration_s, ", ", dt_s);
  }
  if (std::max(f0_hz, f1_hz) >= 0.5 / dt_s) {
    fail("sine_sweep", "frequency ", std::max(f0_hz, f1_hz), " Hz not below Nyquist ", 0.5 / dt_s);
  }
  if (!(taper_s >= 0.0) || 2.0 * taper_s > duration_s) {
    fail("sine_sweep", "taper_s must be in [0, duration/2], got ", taper_s, " for duration ",
         duration_s);
  }
  const auto n = static_cast<std::size_t>(std::llround(duration_s / dt_s)) + 1;
  std::vector<double> a(n);
  const double T = duration_s;
  const double two_pi = 2.0 * std::numbers::pi;
  const bool log_sweep = kind == SweepKind::kLogarithmic && f0_hz != f1_hz;
  const double r = std::log(f1_hz / f0_hz);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    // Phase is the integral of the instantaneous frequency, so phi(0) = 0 and f(t) is exact.
    const double phi = log_sweep ? two_pi * f0_hz * T / r * (std::exp(r * t / T) - 1.0)
                                 : two_pi * (f0_hz * t + 0.5 * (f1_hz - f0_hz) * t * t / T);
    double w = 1.0;
    if (taper_s > 0.0) {
      const double e = std::min(t, T - t);
      if (e < taper_s) w = 0.5 * (1.0 - std::cos(std::numbers::pi * std::max(e, 0.0) / taper_s));
    }
    a[i] = amplitude * w * std::sin(phi);
  }
  return a;
}

std::vector<double> resample_record(const std::vector<double>& samples, double dt_in_s,
                                    double dt_out_s, ResampleMethod method) {
  const std::size_t n = samples.size();
  if (n < 2) fail("resample_record", "need at least 2 samples, got ", n);
  if (!(dt_in_s > 0.0 && dt_out_s > 0.0)) {
    fail("resample_record", "steps must be > 0, got dt_in ", dt_in_s, ", dt_out ", dt_out_s);
  }
  const double t_end = static_cast<double>(n - 1) * dt_in_s;
  const auto m = static_cast<std::size_t>(std::floor(t_end / dt_out_s * (1.0 + 1e-12))) + 1;
  std::vector<double> out(m);
  if (method == ResampleMethod::kCubic) {
    for (std::size_t i = 0; i < m; ++i) {
      out[i] = catmull_rom(samples, dt_in_s, static_cast<double>(i) * dt_out_s);
    }
    return out;
  }
  // Band-limited: detrend the end-to-end line so the periodic extension is continuous.
  const double y0 = samples.front();
  const double slope = (samples.back() - y0) / t_end;
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = samples[i] - y0 - slope * i * dt_in_s;
  const auto l = std::max<std::size_t>(
      2, static_cast<std::size_t>(std::llround(static_cast<double>(n) * dt_in_s / dt_out_s)));
  RealFft fin(n), fout(l);
  std::vector<std::complex<double>> spec(fin.bins()), spec_out(fout.bins(), 0.0);
  fin.forward(d.data(), spec.data());
  const std::size_t keep = std::min(spec.size(), spec_out.size());
  const double scale = static_cast<double>(l) / static_cast<double>(n);
  for (std::size_t k = 0; k < keep; ++k) spec_out[k] = spec[k] * scale;
  // A bin that was the input's Nyquist (even n) is real and stands for +/- f: halve it when it
  // becomes an interior bin, or its energy would double.
  if (n % 2 == 0 && n / 2 < spec_out.size() && (l % 2 != 0 || n / 2 != l / 2)) {
    spec_out[n / 2] *= 0.5;
  }
  if (l % 2 == 0 && l / 2 < keep) spec_out[l / 2] = spec_out[l / 2].real();
  std::vector<double> dense(l);
  fout.inverse(spec_out.data(), dense.data());
  const double h = static_cast<double>(n) * dt_in_s / static_cast<double>(l);
  dense.push_back(dense.front());  // periodic: sample l equals sample 0
  for (std::size_t i = 0; i < m; ++i) {
    const double t = static_cast<double>(i) * dt_out_s;
    out[i] = catmull_rom(dense, h, t) + y0 + slope * t;
  }
  return out;
}

}  // namespace shakelab::signal

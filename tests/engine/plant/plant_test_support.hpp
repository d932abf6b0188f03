#pragma once
// Helpers shared by the plant tests: single-bin DFT over whole periods and a sine-response
// run of the nonlinear simulator.
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"
#include "engine/plant/plant_params.hpp"

namespace shakelab::plant::testing {

inline constexpr double kPi = std::numbers::pi;

/// Fourier coefficient of x at f over samples taken every dt (record = whole periods).
inline std::complex<double> dft_bin(const std::vector<double>& x, double f_hz, double dt_s) {
  std::complex<double> acc = 0.0;
  for (std::size_t n = 0; n < x.size(); ++n) {
    const double ph = 2.0 * kPi * f_hz * static_cast<double>(n) * dt_s;
    acc += x[n] * std::complex<double>(std::cos(ph), -std::sin(ph));
  }
  return acc * (2.0 / static_cast<double>(x.size()));
}

/// Zero-order hold of a sampled sinusoid: its fundamental is the samples' times this.
inline std::complex<double> zoh(double f_hz, double dt_s) {
  const double w = 2.0 * kPi * f_hz;
  const std::complex<double> jwh(0.0, w * dt_s);
  return (1.0 - std::exp(-jwh)) / jwh;
}

struct SineResponse {
  std::complex<double> u;        ///< held valve voltage (fundamental of the samples)
  std::complex<double> a;        ///< table acceleration
  std::complex<double> f_press;  ///< pressure force (P1 - P2) Aw
};

/// Drives the noise-free simulator with u = amp sin(2 pi f t) faded in over fade_s, waits
/// until settle_s, then takes the fundamental over record_s (whole periods of f).
inline SineResponse sine_response(const PlantParams& params, double f_hz, double amp_v,
                                  double fade_s, double settle_s, double record_s) {
  io::SimulatedPlant plant(params);
  const double dt = plant.dt_s();
  const long n_settle = std::lround(settle_s / dt);
  const long n_rec = std::lround(record_s / dt);
  std::vector<double> u, a, fp;
  u.reserve(n_rec);
  a.reserve(n_rec);
  fp.reserve(n_rec);
  const double aw = params.hydraulic.area_m2;
  for (long n = 0; n < n_settle + n_rec; ++n) {
    const double t = static_cast<double>(n) * dt;
    const double env = t < fade_s ? 0.5 - 0.5 * std::cos(kPi * t / fade_s) : 1.0;
    const double cmd = amp_v * env * std::sin(2.0 * kPi * f_hz * t);
    plant.write(cmd);
    if (n >= n_settle) {
      // Input held over [t, t+dt); response sampled at the start of the step too, so both
      // series share the time base t_n.
      const auto m = plant.read();
      u.push_back(cmd);
      a.push_back(m.a_m_s2);
      fp.push_back((m.p1_pa - m.p2_pa) * aw);
    }
    plant.advance();
  }
  return {dft_bin(u, f_hz, dt) * zoh(f_hz, dt), dft_bin(a, f_hz, dt), dft_bin(fp, f_hz, dt)};
}

}  // namespace shakelab::plant::testing

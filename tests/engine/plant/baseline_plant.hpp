#pragma once
// The simulated plant as it was at commit 830f2a4 (before issue 17), frozen, for two uses:
//  - the reference the engine's plant is checked against (test_trajectory_reference): the
//    readable derivative (Eqs 1-9 on PlantState) and the hot path of that commit (compact-state
//    RK4 with FSAL), bit for bit as they were;
//  - the baseline variant of the benchmarks (bench_closed_loop, bench_plant, bench_instructions),
//    so every run prints the old and the new cost side by side.
// Do not "improve" this file: its whole point is to stay what the engine was. Only the engine's
// PlantModel/PlantState/Measurements types are shared (plain data).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "engine/io/measurements.hpp"
#include "engine/plant/plant_model.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/plant/plant_state.hpp"

namespace shakelab::plant::baseline {

#if defined(__GNUC__)
#define SHAKELAB_BASELINE_INLINE inline __attribute__((always_inline))
#else
#define SHAKELAB_BASELINE_INLINE inline
#endif

SHAKELAB_BASELINE_INLINE double orifice_root(double dp_pa, double transition_pa) noexcept {
  const double a = std::abs(dp_pa);
  if (a >= transition_pa) return std::copysign(std::sqrt(a), dp_pa);
  const double r = dp_pa / transition_pa;
  return dp_pa / std::sqrt(transition_pa) * (1.25 - 0.25 * r * r);
}

SHAKELAB_BASELINE_INLINE double end_stop_force(const PlantModel& m, double x_m,
                                               double v_m_s) noexcept {
  const double over_pos = x_m - m.contact_start_m;
  if (over_pos > 0.0) {
    return -std::max(0.0, m.contact_stiffness_n_m * over_pos + m.contact_damping_ns_m * v_m_s);
  }
  const double over_neg = -m.contact_start_m - x_m;
  if (over_neg > 0.0) {
    return std::max(0.0, m.contact_stiffness_n_m * over_neg - m.contact_damping_ns_m * v_m_s);
  }
  return 0.0;
}

// ---- The readable path: Eqs 1-9 on PlantState, as written in the paper. ----

/// Time derivative of the state (Eqs 1-9) for a saturated valve input u_v.
inline PlantStateDerivative derivative(const PlantModel& m, const PlantState& s,
                                       double u_v) noexcept {
  const int n = m.dof;
  PlantStateDerivative d;
  for (int i = 0; i < n; ++i) d.x_m[i] = s.v_m_s[i];
  for (int i = 0; i < n; ++i) {
    const double* rk = &m.minv_k[i * kMaxDof];
    const double* rc = &m.minv_c[i * kMaxDof];
    double acc = 0.0;
    for (int j = 0; j < n; ++j) acc -= rk[j] * s.x_m[j] + rc[j] * s.v_m_s[j];
    d.v_m_s[i] = acc;
  }
  const double v = s.v_m_s[0];
  double f = (s.p1_pa - s.p2_pa) * m.area_m2 - m.rod_damping_ns_m * v;  // Eq 8
  if (m.rail_friction_n > 0.0) {
    f -= m.rail_friction_n * v / std::sqrt(v * v + m.rail_friction_v_sq);
  }
  f += end_stop_force(m, s.x_m[0], v);
  d.v_m_s[0] += f * m.inv_table_mass_1_kg;  // Eq 9

  const double gy = m.flow_gain * s.spool_m;
  const double pt = m.orifice_transition_pa;
  double q1, q2;
  if (s.spool_m >= 0.0) {  // Eqs 2-3
    q1 = gy * orifice_root(m.supply_pa - s.p1_pa, pt);
    q2 = gy * orifice_root(s.p2_pa - m.return_pa, pt);
  } else {
    q1 = gy * orifice_root(s.p1_pa - m.return_pa, pt);
    q2 = gy * orifice_root(m.supply_pa - s.p2_pa, pt);
  }
  const double q12 = m.leak_cross * (s.p1_pa - s.p2_pa);  // Eqs 6-7
  const double q1b = m.leak_b1 * (s.p1_pa - m.bearing1_pa);
  const double q2b = m.leak_b2 * (s.p2_pa - m.bearing2_pa);
  const double x = s.x_m[0];
  const double v1 = m.v0_m3 + m.area_m2 * x;
  const double v2 = m.v0_m3 - m.area_m2 * x;
  const double beta_v1v2 = m.bulk_modulus_pa / (v1 * v2);
  d.p1_pa = beta_v1v2 * v2 * (q1 - q12 - q1b - m.area_m2 * v);             // Eq 4
  d.p2_pa = beta_v1v2 * v1 * (-q2 + q12 - q2b + m.area_m2 * v);            // Eq 5
  d.spool_m = (m.spool_gain_m_v * u_v - s.spool_m) * m.inv_spool_tau_1_s;  // Eq 1
  return d;
}

inline int substeps_needed(const PlantModel& m, const PlantState& s, double u_v) noexcept {
  const double y_bound = std::max(std::abs(s.spool_m), std::abs(m.spool_gain_m_v * u_v));
  const double x = s.x_m[0];
  const double v_min = std::min(m.v0_m3 + m.area_m2 * x, m.v0_m3 - m.area_m2 * x);
  const double slope = m.flow_gain * y_bound * m.orifice_max_slope + m.leak_cross * 2.0 +
                       std::max(m.leak_b1, m.leak_b2);
  const double lambda = m.bulk_modulus_pa * slope / std::max(v_min, 1e-12);
  const double needed = std::ceil(m.dt_s * lambda / 2.0);
  constexpr int kMaxSubsteps = 512;
  const int hyd =
      needed < 1.0 ? 1 : (needed > kMaxSubsteps ? kMaxSubsteps : static_cast<int>(needed));
  return std::max(hyd, m.mech_substeps);
}

inline void apply_constraints(const PlantModel& m, PlantState& s) noexcept {
  s.p1_pa = std::max(s.p1_pa, m.cavitation_pa);
  s.p2_pa = std::max(s.p2_pa, m.cavitation_pa);
  if (s.x_m[0] > m.backstop_m) {
    s.x_m[0] = m.backstop_m;
    s.v_m_s[0] = std::min(s.v_m_s[0], 0.0);
  } else if (s.x_m[0] < -m.backstop_m) {
    s.x_m[0] = -m.backstop_m;
    s.v_m_s[0] = std::max(s.v_m_s[0], 0.0);
  }
}

/// Classical RK4 on PlantState with the readable derivative: the textbook form of the step.
inline void readable_step(const PlantModel& m, PlantState& s, double u_v) noexcept {
  const double u = std::clamp(u_v, -m.valve_limit_v, m.valve_limit_v);
  const int n = substeps_needed(m, s, u);
  const double h = n == 1 ? m.dt_s : m.dt_s / n;
  const auto axpy = [&](const PlantState& a, double c, const PlantStateDerivative& k) {
    PlantState out;
    for (int i = 0; i < m.dof; ++i) {
      out.x_m[i] = a.x_m[i] + c * k.x_m[i];
      out.v_m_s[i] = a.v_m_s[i] + c * k.v_m_s[i];
    }
    out.p1_pa = a.p1_pa + c * k.p1_pa;
    out.p2_pa = a.p2_pa + c * k.p2_pa;
    out.spool_m = a.spool_m + c * k.spool_m;
    return out;
  };
  for (int sub = 0; sub < n; ++sub) {
    const PlantStateDerivative k1 = derivative(m, s, u);
    const PlantStateDerivative k2 = derivative(m, axpy(s, 0.5 * h, k1), u);
    const PlantStateDerivative k3 = derivative(m, axpy(s, 0.5 * h, k2), u);
    const PlantStateDerivative k4 = derivative(m, axpy(s, h, k3), u);
    const double w = h / 6.0;
    for (int i = 0; i < m.dof; ++i) {
      s.x_m[i] += w * (k1.x_m[i] + 2.0 * (k2.x_m[i] + k3.x_m[i]) + k4.x_m[i]);
      s.v_m_s[i] += w * (k1.v_m_s[i] + 2.0 * (k2.v_m_s[i] + k3.v_m_s[i]) + k4.v_m_s[i]);
    }
    s.p1_pa += w * (k1.p1_pa + 2.0 * (k2.p1_pa + k3.p1_pa) + k4.p1_pa);
    s.p2_pa += w * (k1.p2_pa + 2.0 * (k2.p2_pa + k3.p2_pa) + k4.p2_pa);
    s.spool_m += w * (k1.spool_m + 2.0 * (k2.spool_m + k3.spool_m) + k4.spool_m);
    if (n > 1) apply_constraints(m, s);
  }
  apply_constraints(m, s);
}

// ---- The hot path of 830f2a4: compact state, FSAL, per-dof instantiation. ----

template <int N>
struct Compact {
  double x[N];
  double v[N];
  double p1, p2, y;
};

template <int N>
SHAKELAB_BASELINE_INLINE void load(const PlantState& s, Compact<N>& c) noexcept {
  for (int i = 0; i < N; ++i) {
    c.x[i] = s.x_m[i];
    c.v[i] = s.v_m_s[i];
  }
  c.p1 = s.p1_pa;
  c.p2 = s.p2_pa;
  c.y = s.spool_m;
}

template <int N>
SHAKELAB_BASELINE_INLINE void store(const Compact<N>& c, PlantState& s) noexcept {
  for (int i = 0; i < N; ++i) {
    s.x_m[i] = c.x[i];
    s.v_m_s[i] = c.v[i];
  }
  s.p1_pa = c.p1;
  s.p2_pa = c.p2;
  s.spool_m = c.y;
}

template <bool kLeak>
SHAKELAB_BASELINE_INLINE void net_flows(const PlantModel& m, double y, double p1, double p2,
                                        double& n1, double& n2) noexcept {
  const double gy = m.flow_gain * y;
  const double pt2 = m.orifice_transition_pa;
  double q1, q2;
  if (y >= 0.0) {
    q1 = gy * orifice_root(m.supply_pa - p1, pt2);
    q2 = gy * orifice_root(p2 - m.return_pa, pt2);
  } else {
    q1 = gy * orifice_root(p1 - m.return_pa, pt2);
    q2 = gy * orifice_root(m.supply_pa - p2, pt2);
  }
  if constexpr (kLeak) {
    const double q12 = m.leak_cross * (p1 - p2);
    const double q1b = m.leak_b1 * (p1 - m.bearing1_pa);
    const double q2b = m.leak_b2 * (p2 - m.bearing2_pa);
    n1 = q1 - q12 - q1b;
    n2 = -q2 + q12 - q2b;
  } else {
    n1 = q1;
    n2 = -q2;
  }
}

template <int N, bool kLeak>
SHAKELAB_BASELINE_INLINE void derivative_free_c(const PlantModel& m, const Compact<N>& s,
                                                Compact<N>& d) noexcept {
  for (int i = 0; i < N; ++i) d.x[i] = s.v[i];
  for (int i = 0; i < N; ++i) {
    const double* rk = &m.minv_k[i * kMaxDof];
    const double* rc = &m.minv_c[i * kMaxDof];
    double acc = 0.0;
    for (int j = 0; j < N; ++j) acc -= rk[j] * s.x[j] + rc[j] * s.v[j];
    d.v[i] = acc;
  }
  const double v = s.v[0];
  const double x = s.x[0];
  double f = (s.p1 - s.p2) * m.area_m2 - m.rod_damping_ns_m * v;
  if (m.rail_friction_n > 0.0) f -= m.rail_friction_n * v / std::sqrt(v * v + m.rail_friction_v_sq);
  f += end_stop_force(m, x, v);
  d.v[0] += f * m.inv_table_mass_1_kg;
  double n1, n2;
  net_flows<kLeak>(m, s.y, s.p1, s.p2, n1, n2);
  const double v1 = m.v0_m3 + m.area_m2 * x;
  const double v2 = m.v0_m3 - m.area_m2 * x;
  const double beta_v1v2 = m.bulk_modulus_pa / (v1 * v2);
  d.p1 = beta_v1v2 * v2 * (n1 - m.area_m2 * v);
  d.p2 = beta_v1v2 * v1 * (n2 + m.area_m2 * v);
}

template <int N>
SHAKELAB_BASELINE_INLINE void spool_rate_c(const PlantModel& m, const Compact<N>& s, double u_v,
                                           Compact<N>& d) noexcept {
  d.y = (m.spool_gain_m_v * u_v - s.y) * m.inv_spool_tau_1_s;
}

template <int N>
SHAKELAB_BASELINE_INLINE void add_scaled_c(const Compact<N>& s, double h, const Compact<N>& k,
                                           Compact<N>& out) noexcept {
  for (int i = 0; i < N; ++i) {
    out.x[i] = s.x[i] + h * k.x[i];
    out.v[i] = s.v[i] + h * k.v[i];
  }
  out.p1 = s.p1 + h * k.p1;
  out.p2 = s.p2 + h * k.p2;
  out.y = s.y + h * k.y;
}

template <int N, bool kLeak>
inline void rk4_c(const PlantModel& m, Compact<N>& s, const Compact<N>& k1, double u_v,
                  double h_s) noexcept {
  Compact<N> t, k2, k3, k4;
  add_scaled_c<N>(s, 0.5 * h_s, k1, t);
  derivative_free_c<N, kLeak>(m, t, k2);
  spool_rate_c<N>(m, t, u_v, k2);
  add_scaled_c<N>(s, 0.5 * h_s, k2, t);
  derivative_free_c<N, kLeak>(m, t, k3);
  spool_rate_c<N>(m, t, u_v, k3);
  add_scaled_c<N>(s, h_s, k3, t);
  derivative_free_c<N, kLeak>(m, t, k4);
  spool_rate_c<N>(m, t, u_v, k4);
  const double w = h_s / 6.0;
  for (int i = 0; i < N; ++i) {
    s.x[i] += w * (k1.x[i] + 2.0 * (k2.x[i] + k3.x[i]) + k4.x[i]);
    s.v[i] += w * (k1.v[i] + 2.0 * (k2.v[i] + k3.v[i]) + k4.v[i]);
  }
  s.p1 += w * (k1.p1 + 2.0 * (k2.p1 + k3.p1) + k4.p1);
  s.p2 += w * (k1.p2 + 2.0 * (k2.p2 + k3.p2) + k4.p2);
  s.y += w * (k1.y + 2.0 * (k2.y + k3.y) + k4.y);
}

SHAKELAB_BASELINE_INLINE void constrain_c(const PlantModel& m, double& p1, double& p2, double& x0,
                                          double& v0) noexcept {
  p1 = std::max(p1, m.cavitation_pa);
  p2 = std::max(p2, m.cavitation_pa);
  if (x0 > m.backstop_m) {
    x0 = m.backstop_m;
    v0 = std::min(v0, 0.0);
  } else if (x0 < -m.backstop_m) {
    x0 = -m.backstop_m;
    v0 = std::max(v0, 0.0);
  }
}

template <int N, bool kLeak>
inline void step_cached_n(const PlantModel& m, PlantState& s, double u, int n,
                          PlantStateDerivative& d) noexcept {
  Compact<N> c, k1;
  load<N>(s, c);
  load<N>(d, k1);
  spool_rate_c<N>(m, c, u, k1);
  if (n == 1) {
    rk4_c<N, kLeak>(m, c, k1, u, m.dt_s);
  } else {
    const double h = m.dt_s / n;
    for (int i = 0; i < n; ++i) {
      if (i > 0) {
        derivative_free_c<N, kLeak>(m, c, k1);
        spool_rate_c<N>(m, c, u, k1);
      }
      rk4_c<N, kLeak>(m, c, k1, u, h);
      constrain_c(m, c.p1, c.p2, c.x[0], c.v[0]);
    }
  }
  constrain_c(m, c.p1, c.p2, c.x[0], c.v[0]);
  store<N>(c, s);
  derivative_free_c<N, kLeak>(m, c, k1);
  spool_rate_c<N>(m, c, u, k1);
  store<N>(k1, d);
}

template <int N>
inline void step_cached_leak(const PlantModel& m, PlantState& s, double u, int n,
                             PlantStateDerivative& d) noexcept {
  if (m.leak_cross != 0.0 || m.leak_b1 != 0.0 || m.leak_b2 != 0.0) {
    step_cached_n<N, true>(m, s, u, n, d);
  } else {
    step_cached_n<N, false>(m, s, u, n, d);
  }
}

/// The FSAL step of 830f2a4 (see engine/plant/dynamics.hpp of that commit). Out of line, as it
/// was, so that the benchmarks compare like with like.
[[gnu::noinline]] inline void step(const PlantModel& m, PlantState& s, double u_v,
                                   PlantStateDerivative& d) noexcept {
  const double u = std::clamp(u_v, -m.valve_limit_v, m.valve_limit_v);
  const int n = substeps_needed(m, s, u);
  static_assert(kMaxDof == 9, "extend the dispatch");
  switch (m.dof) {
    case 1:
      return step_cached_leak<1>(m, s, u, n, d);
    case 2:
      return step_cached_leak<2>(m, s, u, n, d);
    case 3:
      return step_cached_leak<3>(m, s, u, n, d);
    case 4:
      return step_cached_leak<4>(m, s, u, n, d);
    case 5:
      return step_cached_leak<5>(m, s, u, n, d);
    case 6:
      return step_cached_leak<6>(m, s, u, n, d);
    case 7:
      return step_cached_leak<7>(m, s, u, n, d);
    case 8:
      return step_cached_leak<8>(m, s, u, n, d);
    default:
      return step_cached_leak<9>(m, s, u, n, d);
  }
}

// ---- The noise generator of 830f2a4: xoshiro256** + 128-layer ziggurat. ----

class GaussianRng {
 public:
  explicit GaussianRng(std::uint64_t seed_value = 1) noexcept {
    const double m1 = 2147483648.0;
    const double vn = 9.91256303526217e-3;
    double dn = kR;
    double tn = dn;
    const double q = vn / std::exp(-0.5 * dn * dn);
    kn_[0] = static_cast<std::uint32_t>((dn / q) * m1);
    kn_[1] = 0;
    wn_[0] = q / m1;
    wn_[127] = dn / m1;
    fn_[0] = 1.0;
    fn_[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      kn_[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      fn_[i] = std::exp(-0.5 * dn * dn);
      wn_[i] = dn / m1;
    }
    seed(seed_value);
  }
  void seed(std::uint64_t seed_value) noexcept {
    std::uint64_t x = seed_value;
    for (auto& w : s_) {
      std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  std::uint64_t next_u64() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  double uniform() noexcept { return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53; }
  // Out of line, as it was (a call per draw, the tail a second function).
  [[gnu::noinline]] double normal() noexcept {
    const std::uint64_t r = next_u64();
    const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(r >> 32));
    const auto iz = static_cast<std::uint32_t>(r & 127u);
    const std::uint32_t abs_hz = hz < 0
                                     ? static_cast<std::uint32_t>(-(static_cast<std::int64_t>(hz)))
                                     : static_cast<std::uint32_t>(hz);
    if (abs_hz < kn_[iz]) return hz * wn_[iz];
    return normal_tail(hz, iz);
  }

 private:
  static constexpr double kR = 3.442619855899;
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  [[gnu::noinline]] double normal_tail(std::int32_t hz, std::uint32_t iz) noexcept {
    for (;;) {
      double x = hz * wn_[iz];
      if (iz == 0) {
        double y = 0.0;
        do {
          x = -std::log(uniform()) / kR;
          y = -std::log(uniform());
        } while (y + y < x * x);
        return hz > 0 ? kR + x : -kR - x;
      }
      if (fn_[iz] + uniform() * (fn_[iz - 1] - fn_[iz]) < std::exp(-0.5 * x * x)) return x;
      const std::uint64_t r = next_u64();
      hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(r >> 32));
      iz = static_cast<std::uint32_t>(r & 127u);
      const std::uint32_t abs_hz =
          hz < 0 ? static_cast<std::uint32_t>(-(static_cast<std::int64_t>(hz)))
                 : static_cast<std::uint32_t>(hz);
      if (abs_hz < kn_[iz]) return hz * wn_[iz];
    }
  }
  std::array<std::uint64_t, 4> s_{};
  std::array<std::uint32_t, 128> kn_{};
  std::array<double, 128> wn_{};
  std::array<double, 128> fn_{};
};

// ---- SimulatedPlant of 830f2a4 (read/write/advance; no io::Plant base, so that this frozen
// copy does not follow changes of that interface). ----

class SimulatedPlant {
 public:
  SimulatedPlant(const PlantParams& params, bool noise, std::uint64_t seed)
      : params_(params), model_(make_plant_model(params)), noise_(noise), seed_(seed), rng_(seed) {
    const auto& g = params_.sensors;
    const double rms = g.noise_rms_v;
    scale_.x = rms * g.displacement_gain_m_v;
    scale_.a = rms * g.accel_gain_m_s2_v;
    scale_.spool = rms * g.spool_gain_m_v;
    scale_.p = rms * g.pressure_gain_pa_v;
    scale_.valve = rms * g.valve_gain_v_v;
    scale_.force = rms * g.force_gain_n_v;
    reset();
  }
  void reset() {
    state_ = rest_state(model_);
    t_s_ = 0.0;
    cycles_ = 0;
    cmd_v_ = 0.0;
    rng_.seed(seed_);
    draw_noise();
    deriv_ = derivative(model_, state_, 0.0);
    update_measurements();
  }
  [[nodiscard]] io::Measurements read() const noexcept { return meas_; }
  void write(double valve_v) noexcept {
    cmd_v_ = std::clamp(valve_v, -model_.valve_limit_v, model_.valve_limit_v);
  }
  [[gnu::noinline]] void advance() noexcept {
    const double u = std::clamp(cmd_v_ + n_.valve, -model_.valve_limit_v, model_.valve_limit_v);
    step(model_, state_, u, deriv_);
    ++cycles_;
    t_s_ = static_cast<double>(cycles_) * model_.dt_s;
    draw_noise();
    update_measurements();
  }
  [[nodiscard]] const PlantState& true_state() const noexcept { return state_; }
  [[nodiscard]] double true_table_accel_m_s2() const noexcept { return deriv_.v_m_s[0]; }
  [[nodiscard]] const PlantModel& model() const noexcept { return model_; }

 private:
  void draw_noise() noexcept {
    if (!noise_) {
      n_ = Noise{};
      return;
    }
    n_.x = scale_.x * rng_.normal();
    n_.a = scale_.a * rng_.normal();
    n_.spool = scale_.spool * rng_.normal();
    n_.p1 = scale_.p * rng_.normal();
    n_.p2 = scale_.p * rng_.normal();
    n_.ps = scale_.p * rng_.normal();
    n_.pr = scale_.p * rng_.normal();
    n_.valve = scale_.valve * rng_.normal();
    n_.force = params_.sensors.force_gain_n_v > 0.0 ? scale_.force * rng_.normal() : 0.0;
  }
  void update_measurements() noexcept {
    const double a_true = deriv_.v_m_s[0];
    const double v = state_.v_m_s[0];
    io::Measurements m;
    m.t_s = t_s_;
    m.x_m = state_.x_m[0] + n_.x;
    m.a_m_s2 = a_true + n_.a;
    m.spool_m = state_.spool_m + n_.spool;
    m.p1_pa = state_.p1_pa + n_.p1;
    m.p2_pa = state_.p2_pa + n_.p2;
    m.ps_pa = model_.supply_pa + n_.ps;
    m.pr_pa = model_.return_pa + n_.pr;
    const double mp = model_.rod_mass_kg;
    const double aw = model_.area_m2;
    const double cp = model_.rod_damping_ns_m;
    if (params_.sensors.force_gain_n_v > 0.0) {
      m.load_cell_n = mp * a_true - (state_.p1_pa - state_.p2_pa) * aw + cp * v + n_.force;
    } else {
      m.load_cell_n = mp * m.a_m_s2 - (m.p1_pa - m.p2_pa) * aw + cp * v;
    }
    m.valve_cmd_v = cmd_v_;
    meas_ = m;
  }

  PlantParams params_;
  PlantModel model_;
  PlantState state_;
  PlantStateDerivative deriv_;
  bool noise_;
  std::uint64_t seed_;
  GaussianRng rng_;
  double t_s_ = 0.0;
  long long cycles_ = 0;
  double cmd_v_ = 0.0;
  struct Scale {
    double x = 0, a = 0, spool = 0, p = 0, valve = 0, force = 0;
  } scale_;
  struct Noise {
    double x = 0, a = 0, spool = 0, p1 = 0, p2 = 0, ps = 0, pr = 0, force = 0, valve = 0;
  } n_;
  io::Measurements meas_;
};

}  // namespace shakelab::plant::baseline

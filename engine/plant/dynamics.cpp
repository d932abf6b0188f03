#include "engine/plant/dynamics.hpp"

#include <algorithm>
#include <cmath>

namespace shakelab::plant {

namespace {
// GCC's inliner stops at the size of the unrolled RK4; the hot helpers must be inlined for the
// per-stage code to stay in registers (measured: +6 % instructions when they are calls).
#if defined(__GNUC__)
#define SHAKELAB_HOT_INLINE inline __attribute__((always_inline))
#else
#define SHAKELAB_HOT_INLINE inline
#endif

SHAKELAB_HOT_INLINE double orifice_root_inline(double dp_pa, double transition_pa) noexcept {
  // Turbulent orifice sgn(dp) sqrt|dp| (Eqs 2-3), exact for |dp| >= p_tr; inside, the odd
  // polynomial (dp/sqrt(p_tr)) (5/4 - (dp/p_tr)^2/4), which matches value and slope at
  // +-p_tr (C1) and has the finite slope 1.25/sqrt(p_tr) at dp = 0 instead of sqrt's infinite
  // one (a laminar transition, as hydraulic simulators use). One sqrt per call.
  const double a = std::abs(dp_pa);
  if (a >= transition_pa) return std::copysign(std::sqrt(a), dp_pa);
  const double r = dp_pa / transition_pa;
  return dp_pa / std::sqrt(transition_pa) * (1.25 - 0.25 * r * r);
}
}  // namespace

double orifice_root(double dp_pa, double transition_pa) noexcept {
  return orifice_root_inline(dp_pa, transition_pa);
}

ChamberFlows chamber_flows(const PlantModel& m, const PlantState& s) noexcept {
  ChamberFlows f;
  const double gy = m.flow_gain * s.spool_m;
  const double pt2 = m.orifice_transition_pa;
  if (s.spool_m >= 0.0) {
    // Eq 2-3, y >= 0: supply -> chamber 1, chamber 2 -> return.
    f.q1_m3_s = gy * orifice_root(m.supply_pa - s.p1_pa, pt2);
    f.q2_m3_s = gy * orifice_root(s.p2_pa - m.return_pa, pt2);
  } else {
    // y < 0: chamber 1 -> return, supply -> chamber 2. model.md: the printed sgn(P1-Ps) is a
    // typo; the paper's own F1- (Eq 16) uses P1-PR. With y < 0 both flows are negative in
    // normal operation (Q1 leaves chamber 1, Q2 "out of chamber 2" is negative = inflow).
    f.q1_m3_s = gy * orifice_root(s.p1_pa - m.return_pa, pt2);
    f.q2_m3_s = gy * orifice_root(m.supply_pa - s.p2_pa, pt2);
  }
  // Laminar leakage, Eqs 6-7 (coefficients default to 0).
  f.q12_m3_s = m.leak_cross * (s.p1_pa - s.p2_pa);
  f.q1b_m3_s = m.leak_b1 * (s.p1_pa - m.bearing1_pa);
  f.q2b_m3_s = m.leak_b2 * (s.p2_pa - m.bearing2_pa);
  return f;
}

namespace {
// Inlined into every derivative evaluation (the out-of-line call cost more than the tests).
SHAKELAB_HOT_INLINE double end_stop_force_inline(const PlantModel& m, double x_m,
                                                 double v_m_s) noexcept {
  // Unilateral spring-damper buffer: it pushes back, never pulls (force clipped at 0).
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
}  // namespace

double end_stop_force_n(const PlantModel& m, double x_m, double v_m_s) noexcept {
  return end_stop_force_inline(m, x_m, v_m_s);
}

namespace {

// Force on the table dof other than the structure's own springs and dampers: Eq 8 pressure
// force minus rod friction, minus rail friction, plus the end-stop buffer.
inline double table_force(const PlantModel& m, const PlantState& s) noexcept {
  const double v = s.v_m_s[0];
  double f = (s.p1_pa - s.p2_pa) * m.area_m2 - m.rod_damping_ns_m * v;  // Eq 8
  if (m.rail_friction_n > 0.0) {
    // Coulomb friction, smoothed over |v| < v_s so the derivative stays Lipschitz.
    f -= m.rail_friction_n * v / std::sqrt(v * v + m.rail_friction_v_sq);
  }
  f += end_stop_force_inline(m, s.x_m[0], v);
  return f;
}

// The hot path is instantiated per dof (1..kMaxDof) so the small matrix products unroll.
template <int N>
inline void accel_into(const PlantModel& m, const PlantState& s, double* a) noexcept {
  for (int i = 0; i < N; ++i) {
    const double* rk = &m.minv_k[i * kMaxDof];
    const double* rc = &m.minv_c[i * kMaxDof];
    double acc = 0.0;
    for (int j = 0; j < N; ++j) acc -= rk[j] * s.x_m[j] + rc[j] * s.v_m_s[j];
    a[i] = acc;
  }
  a[0] += table_force(m, s) * m.inv_table_mass_1_kg;  // Eq 9, right-hand side {Ft - Ffr,g, 0..}
}

template <int N>
inline PlantStateDerivative derivative_n(const PlantModel& m, const PlantState& s,
                                         double u_v) noexcept {
  PlantStateDerivative d;
  for (int i = 0; i < N; ++i) d.x_m[i] = s.v_m_s[i];
  accel_into<N>(m, s, d.v_m_s.data());

  // Chambers, Eqs 4-5: (v0 +- Aw x) dP/dt / beta -+ Aw dx/dt = flows. The volumes stay
  // positive because the stroke is clamped at backstop_m < v0/Aw (apply_constraints).
  const ChamberFlows f = chamber_flows(m, s);
  const double x = s.x_m[0];
  const double v = s.v_m_s[0];
  const double v1 = m.v0_m3 + m.area_m2 * x;
  const double v2 = m.v0_m3 - m.area_m2 * x;
  const double beta_v1v2 = m.bulk_modulus_pa / (v1 * v2);  // one division for both chambers
  d.p1_pa = beta_v1v2 * v2 * (f.q1_m3_s - f.q12_m3_s - f.q1b_m3_s - m.area_m2 * v);
  d.p2_pa = beta_v1v2 * v1 * (-f.q2_m3_s + f.q12_m3_s - f.q2b_m3_s + m.area_m2 * v);

  // Spool, Eq 1: tau dy/dt + y = C_sp u.
  d.spool_m = (m.spool_gain_m_v * u_v - s.spool_m) * m.inv_spool_tau_1_s;
  return d;
}

// The integrator works on a compact copy holding only the model's dof (2N + 3 doubles instead
// of the 21 of PlantState): no copying or zeroing of unused storeys per stage. The arithmetic
// is the same expression for expression as derivative_n / accel_into, so results are
// bit-identical to integrating PlantState.
template <int N>
struct Compact {
  double x[N];
  double v[N];
  double p1, p2, y;
};

template <int N>
SHAKELAB_HOT_INLINE void load(const PlantState& s, Compact<N>& c) noexcept {
  for (int i = 0; i < N; ++i) {
    c.x[i] = s.x_m[i];
    c.v[i] = s.v_m_s[i];
  }
  c.p1 = s.p1_pa;
  c.p2 = s.p2_pa;
  c.y = s.spool_m;
}

template <int N>
SHAKELAB_HOT_INLINE void store(const Compact<N>& c, PlantState& s) noexcept {
  for (int i = 0; i < N; ++i) {
    s.x_m[i] = c.x[i];
    s.v_m_s[i] = c.v[i];
  }
  s.p1_pa = c.p1;
  s.p2_pa = c.p2;
  s.spool_m = c.y;
}

// Eqs 2-3 and 6-7 as in chamber_flows(), on loose arguments. Returns the net flows into
// chamber 1 and out of chamber 2 before the piston terms: q1 - q12 - q1b and -q2 + q12 - q2b.
template <bool kLeak>
SHAKELAB_HOT_INLINE void net_flows(const PlantModel& m, double y, double p1, double p2, double& n1,
                                   double& n2) noexcept {
  const double gy = m.flow_gain * y;
  const double pt2 = m.orifice_transition_pa;
  double q1, q2;
  if (y >= 0.0) {
    q1 = gy * orifice_root_inline(m.supply_pa - p1, pt2);
    q2 = gy * orifice_root_inline(p2 - m.return_pa, pt2);
  } else {
    q1 = gy * orifice_root_inline(p1 - m.return_pa, pt2);
    q2 = gy * orifice_root_inline(m.supply_pa - p2, pt2);
  }
  if constexpr (kLeak) {
    const double q12 = m.leak_cross * (p1 - p2);
    const double q1b = m.leak_b1 * (p1 - m.bearing1_pa);
    const double q2b = m.leak_b2 * (p2 - m.bearing2_pa);
    n1 = q1 - q12 - q1b;
    n2 = -q2 + q12 - q2b;
  } else {
    // All leakage coefficients zero (the paper's case): the leak terms are exact zeros and
    // subtracting them changes nothing but the sign of a zero flow.
    n1 = q1;
    n2 = -q2;
  }
}

// derivative_n on the compact state, spool rate excluded (the only input-dependent entry).
template <int N, bool kLeak>
SHAKELAB_HOT_INLINE void derivative_free_c(const PlantModel& m, const Compact<N>& s,
                                           Compact<N>& d) noexcept {
  for (int i = 0; i < N; ++i) d.x[i] = s.v[i];
  for (int i = 0; i < N; ++i) {
    const double* rk = &m.minv_k[i * kMaxDof];
    const double* rc = &m.minv_c[i * kMaxDof];
    double acc = 0.0;
    for (int j = 0; j < N; ++j) acc -= rk[j] * s.x[j] + rc[j] * s.v[j];
    d.v[i] = acc;
  }
  // table_force() on the compact state (Eq 8, rail friction, end-stop buffer).
  const double v = s.v[0];
  const double x = s.x[0];
  double f = (s.p1 - s.p2) * m.area_m2 - m.rod_damping_ns_m * v;
  if (m.rail_friction_n > 0.0) f -= m.rail_friction_n * v / std::sqrt(v * v + m.rail_friction_v_sq);
  f += end_stop_force_inline(m, x, v);
  d.v[0] += f * m.inv_table_mass_1_kg;  // Eq 9

  double n1, n2;
  net_flows<kLeak>(m, s.y, s.p1, s.p2, n1, n2);
  const double v1 = m.v0_m3 + m.area_m2 * x;
  const double v2 = m.v0_m3 - m.area_m2 * x;
  const double beta_v1v2 = m.bulk_modulus_pa / (v1 * v2);  // Eqs 4-5, one division
  d.p1 = beta_v1v2 * v2 * (n1 - m.area_m2 * v);
  d.p2 = beta_v1v2 * v1 * (n2 + m.area_m2 * v);
}

template <int N>
SHAKELAB_HOT_INLINE void spool_rate_c(const PlantModel& m, const Compact<N>& s, double u_v,
                                      Compact<N>& d) noexcept {
  d.y = (m.spool_gain_m_v * u_v - s.y) * m.inv_spool_tau_1_s;  // Eq 1
}

template <int N>
SHAKELAB_HOT_INLINE void add_scaled_c(const Compact<N>& s, double h, const Compact<N>& k,
                                      Compact<N>& out) noexcept {
  for (int i = 0; i < N; ++i) {
    out.x[i] = s.x[i] + h * k.x[i];
    out.v[i] = s.v[i] + h * k.v[i];
  }
  out.p1 = s.p1 + h * k.p1;
  out.p2 = s.p2 + h * k.p2;
  out.y = s.y + h * k.y;
}

// One RK4 step from s with k1 already holding the derivative at s (spool entry included).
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

template <int N, bool kLeak>
inline void rk4_n(const PlantModel& m, PlantState& s, double u_v, double h_s) noexcept {
  Compact<N> c, k1;
  load<N>(s, c);
  derivative_free_c<N, kLeak>(m, c, k1);
  spool_rate_c<N>(m, c, u_v, k1);
  rk4_c<N, kLeak>(m, c, k1, u_v, h_s);
  store<N>(c, s);
}

SHAKELAB_HOT_INLINE void constrain_c(const PlantModel& m, double& p1, double& p2, double& x0,
                                     double& v0) noexcept {
  // Same rules as apply_constraints().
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

// step() with the derivative at the start state supplied (d) and returned at the end state.
// The first RK4 stage of a step is the derivative at its start state; everything in it but the
// spool rate is independent of the valve input, so the end-of-step evaluation the sensors need
// anyway (the measured acceleration) doubles as the next step's first stage (FSAL).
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

inline bool has_leakage(const PlantModel& m) noexcept {
  return m.leak_cross != 0.0 || m.leak_b1 != 0.0 || m.leak_b2 != 0.0;
}

template <template <int> class F, typename... Args>
inline auto dispatch(int dof, Args&&... args) noexcept {
  static_assert(kMaxDof == 9, "extend the dispatch table");
  switch (dof) {
    case 1:
      return F<1>::run(args...);
    case 2:
      return F<2>::run(args...);
    case 3:
      return F<3>::run(args...);
    case 4:
      return F<4>::run(args...);
    case 5:
      return F<5>::run(args...);
    case 6:
      return F<6>::run(args...);
    case 7:
      return F<7>::run(args...);
    case 8:
      return F<8>::run(args...);
    default:
      return F<9>::run(args...);
  }
}

template <int N>
struct AccelOp {
  static void run(const PlantModel& m, const PlantState& s, double* a) noexcept {
    accel_into<N>(m, s, a);
  }
};
template <int N>
struct DerivOp {
  static PlantStateDerivative run(const PlantModel& m, const PlantState& s, double u) noexcept {
    return derivative_n<N>(m, s, u);
  }
};
template <int N>
struct StepCachedOp {
  static void run(const PlantModel& m, PlantState& s, double u, int n,
                  PlantStateDerivative& d) noexcept {
    if (has_leakage(m)) {
      step_cached_n<N, true>(m, s, u, n, d);
    } else {
      step_cached_n<N, false>(m, s, u, n, d);
    }
  }
};
template <int N>
struct Rk4Op {
  static void run(const PlantModel& m, PlantState& s, double u, double h) noexcept {
    if (has_leakage(m)) {
      rk4_n<N, true>(m, s, u, h);
    } else {
      rk4_n<N, false>(m, s, u, h);
    }
  }
};

}  // namespace

void accelerations(const PlantModel& m, const PlantState& s, double* accel_m_s2) noexcept {
  dispatch<AccelOp>(m.dof, m, s, accel_m_s2);
}

PlantStateDerivative derivative(const PlantModel& m, const PlantState& s, double u_v) noexcept {
  return dispatch<DerivOp>(m.dof, m, s, u_v);
}

void rk4_step(const PlantModel& m, PlantState& s, double u_v, double h_s) noexcept {
  dispatch<Rk4Op>(m.dof, m, s, u_v, h_s);
}

int substeps_needed(const PlantModel& m, const PlantState& s, double u_v) noexcept {
  // The spool moves little within a step (tau = 10 ms); bound |y| by the larger of its
  // present value and its target.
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

void apply_constraints(const PlantModel& m, PlantState& s) noexcept {
  // Cavitation: a chamber cannot hold oil below its vapour pressure; the oil column parts
  // and the pressure stays at the floor (the void volume is not tracked).
  s.p1_pa = std::max(s.p1_pa, m.cavitation_pa);
  s.p2_pa = std::max(s.p2_pa, m.cavitation_pa);
  // Hard stop: only reached if the buffer were overrun; the piston stops dead.
  if (s.x_m[0] > m.backstop_m) {
    s.x_m[0] = m.backstop_m;
    s.v_m_s[0] = std::min(s.v_m_s[0], 0.0);
  } else if (s.x_m[0] < -m.backstop_m) {
    s.x_m[0] = -m.backstop_m;
    s.v_m_s[0] = std::max(s.v_m_s[0], 0.0);
  }
}

void step(const PlantModel& m, PlantState& s, double u_v) noexcept {
  const double u = std::clamp(u_v, -m.valve_limit_v, m.valve_limit_v);
  const int n = substeps_needed(m, s, u);
  if (n == 1) {
    rk4_step(m, s, u, m.dt_s);
  } else {
    const double h = m.dt_s / n;
    for (int i = 0; i < n; ++i) {
      rk4_step(m, s, u, h);
      apply_constraints(m, s);
    }
  }
  apply_constraints(m, s);
}

void step(const PlantModel& m, PlantState& s, double u_v, PlantStateDerivative& d) noexcept {
  const double u = std::clamp(u_v, -m.valve_limit_v, m.valve_limit_v);
  const int n = substeps_needed(m, s, u);
  dispatch<StepCachedOp>(m.dof, m, s, u, n, d);
}

}  // namespace shakelab::plant

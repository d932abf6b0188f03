#include "engine/plant/dynamics.hpp"

#include <algorithm>
#include <bit>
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

// The two chambers are computed side by side as the lanes of one 2-vector (lane 0 chamber 1,
// lane 1 chamber 2): one square root, one multiply... instead of two. GCC/Clang vector
// extensions: SSE2 on x86-64, NEON on AArch64, scalar code elsewhere. Every lane operation is
// the scalar expression of Eqs 2-7 (a - b written as a + (-b), which IEEE 754 defines as the
// same), so the results are bit-identical to the scalar code (test_trajectory_reference).
using Pair = double __attribute__((vector_size(16)));
using PairBits = long long __attribute__((vector_size(16)));

SHAKELAB_HOT_INLINE Pair splat(double a) noexcept { return Pair{a, a}; }
/// Flips the sign of the lanes whose mask lane is the sign bit: exact negation, one logic
/// operation instead of a multiply on the critical path of the chamber pressures.
SHAKELAB_HOT_INLINE Pair flip(Pair a, PairBits mask) noexcept {
  return std::bit_cast<Pair>(std::bit_cast<PairBits>(a) ^ mask);
}
constexpr long long kSign = static_cast<long long>(0x8000000000000000ull);
SHAKELAB_HOT_INLINE Pair abs2(Pair a) noexcept { return Pair{std::abs(a[0]), std::abs(a[1])}; }
SHAKELAB_HOT_INLINE Pair sqrt2(Pair a) noexcept { return Pair{std::sqrt(a[0]), std::sqrt(a[1])}; }
SHAKELAB_HOT_INLINE Pair copysign2(Pair a, Pair s) noexcept {
  return Pair{std::copysign(a[0], s[0]), std::copysign(a[1], s[1])};
}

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

// orifice_root on both lanes. In normal operation both drops exceed p_tr (several MPa against
// 0.2 MPa) and one packed square root serves both chambers; otherwise lane by lane.
SHAKELAB_HOT_INLINE Pair orifice_root2(Pair dp, double transition_pa) noexcept {
  const Pair a = abs2(dp);
  const PairBits beyond = a >= splat(transition_pa);  // lane masks, all ones where true
  if (__builtin_expect((beyond[0] & beyond[1]) != 0, 1)) return copysign2(sqrt2(a), dp);
  return Pair{orifice_root_inline(dp[0], transition_pa), orifice_root_inline(dp[1], transition_pa)};
}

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

// The integrator's state: only the model's dof (2N + 3 doubles instead of the 21 of
// PlantState), in Pairs: displacements and velocities two dof at a time (the last Pair
// zero-padded for odd N), the chamber pressures as one Pair.
template <int N>
struct Compact {
  static constexpr int kPairs = (N + 1) / 2;
  Pair x[kPairs];
  Pair v[kPairs];
  Pair p;  ///< P1, P2
  double y;
};

template <int N>
SHAKELAB_HOT_INLINE void load(const PlantState& s, Compact<N>& c) noexcept {
  for (int k = 0; k < Compact<N>::kPairs; ++k) {
    const bool pad = 2 * k + 1 >= N;
    c.x[k] = Pair{s.x_m[2 * k], pad ? 0.0 : s.x_m[2 * k + 1]};
    c.v[k] = Pair{s.v_m_s[2 * k], pad ? 0.0 : s.v_m_s[2 * k + 1]};
  }
  c.p = Pair{s.p1_pa, s.p2_pa};
  c.y = s.spool_m;
}

template <int N>
SHAKELAB_HOT_INLINE void store(const Compact<N>& c, PlantState& s) noexcept {
  for (int i = 0; i < N; ++i) {
    s.x_m[i] = c.x[i / 2][i % 2];
    s.v_m_s[i] = c.v[i / 2][i % 2];
  }
  s.p1_pa = c.p[0];
  s.p2_pa = c.p[1];
  s.spool_m = c.y;
}

SHAKELAB_HOT_INLINE Pair load_pair(const double* a) noexcept {
  Pair r;
  __builtin_memcpy(&r, a, sizeof r);
  return r;
}

// What a step needs of the model besides PlantModel itself: the input-dependent constants and
// the lane constants of the flows, computed once per step instead of once per stage.
struct StepConsts {
  double spool_target_rate;  ///< C_sp u (Eq 1, times 1/tau below)
  Pair offset_pos;           ///< y >= 0: drops (Ps - P1, P2 - PR) = (-P1, P2) + offset
  Pair offset_neg;           ///< y < 0:  drops (P1 - PR, Ps - P2) = (P1, -P2) + offset
};

SHAKELAB_HOT_INLINE StepConsts step_consts(const PlantModel& m, double u_v) noexcept {
  StepConsts k;
  k.spool_target_rate = m.spool_gain_m_v * u_v;
  k.offset_pos = Pair{m.supply_pa, -m.return_pa};
  k.offset_neg = Pair{-m.return_pa, m.supply_pa};
  return k;
}

// Time derivative of the compact state (Eqs 1-9); the whole right-hand side.
template <int N, bool kLeak>
SHAKELAB_HOT_INLINE void derivative_c(const PlantModel& m, const StepConsts& sc,
                                      const Compact<N>& s, Compact<N>& d) noexcept {
  constexpr int kPairs = Compact<N>::kPairs;
  for (int k = 0; k < kPairs; ++k) d.x[k] = s.v[k];
  // Eq 9: -M^-1 (K x + C v). Two rows at a time, column by column; each row is still the sum
  // 0 - (K_i0 x0 + C_i0 v0) - (K_i1 x1 + C_i1 v1) - ... in the order j = 0..N-1.
  Pair acc[kPairs] = {};
  for (int j = 0; j < N; ++j) {
    const Pair xj = splat(s.x[j / 2][j % 2]);
    const Pair vj = splat(s.v[j / 2][j % 2]);
    const double* kc = &m.minv_k_cols[static_cast<std::size_t>(j * kMaxDofPairs * 2)];
    const double* cc = &m.minv_c_cols[static_cast<std::size_t>(j * kMaxDofPairs * 2)];
    for (int k = 0; k < kPairs; ++k) {
      acc[k] = acc[k] - (load_pair(kc + 2 * k) * xj + load_pair(cc + 2 * k) * vj);
    }
  }
  // Table force: Eq 8 pressure force minus rod friction, rail friction, end-stop buffer.
  const double v = s.v[0][0];
  const double x = s.x[0][0];
  double f = (s.p[0] - s.p[1]) * m.area_m2 - m.rod_damping_ns_m * v;
  if (m.rail_friction_n > 0.0) {
    // Coulomb friction, smoothed over |v| < v_s so the derivative stays Lipschitz.
    f -= m.rail_friction_n * v / std::sqrt(v * v + m.rail_friction_v_sq);
  }
  f += end_stop_force_inline(m, x, v);
  acc[0][0] += f * m.inv_table_mass_1_kg;  // Eq 9, right-hand side {Ft - Ffr,g, 0..}
  for (int k = 0; k < kPairs; ++k) d.v[k] = acc[k];

  // Eqs 2-3 (y < 0 branch corrected as in model.md): Q1 into chamber 1, Q2 out of chamber 2.
  const bool positive = s.y >= 0.0;
  const Pair drop = positive ? flip(s.p, PairBits{kSign, 0}) + sc.offset_pos
                             : flip(s.p, PairBits{0, kSign}) + sc.offset_neg;
  // Net flows into chamber 1 and out of chamber 2, (Q1, -Q2) = (g y, -g y) * roots (negating
  // a factor negates the rounded product exactly), minus leakage (Eqs 6-7).
  const double gy = m.flow_gain * s.y;
  Pair net = Pair{gy, -gy} * orifice_root2(drop, m.orifice_transition_pa);
  if constexpr (kLeak) {
    const double q12 = m.leak_cross * (s.p[0] - s.p[1]);
    net = net + Pair{-q12, q12};
    net = net - Pair{m.leak_b1, m.leak_b2} * (s.p - Pair{m.bearing1_pa, m.bearing2_pa});
  }
  // Eqs 4-5: (v0 +- Aw x) dP/dt / beta -+ Aw dx/dt = flows. Volumes (V2, V1) in lane order of
  // the factor they multiply: dP1 = beta/(V1 V2) V2 (n1 - Aw v), dP2 = beta/(V1 V2) V1 (n2 + Aw v).
  // They stay positive because the stroke is clamped at backstop_m < v0/Aw.
  const double ax = m.area_m2 * x;
  const double av = m.area_m2 * v;
  const Pair vol = splat(m.v0_m3) + Pair{-ax, ax};
  const double beta_v1v2 = m.bulk_modulus_pa / (vol[1] * vol[0]);  // one division, both chambers
  d.p = (splat(beta_v1v2) * vol) * (net + Pair{-av, av});

  d.y = (sc.spool_target_rate - s.y) * m.inv_spool_tau_1_s;  // Eq 1
}

template <int N>
SHAKELAB_HOT_INLINE void add_scaled_c(const Compact<N>& s, double h, const Compact<N>& k,
                                      Compact<N>& out) noexcept {
  for (int i = 0; i < Compact<N>::kPairs; ++i) {
    out.x[i] = s.x[i] + splat(h) * k.x[i];
    out.v[i] = s.v[i] + splat(h) * k.v[i];
  }
  out.p = s.p + splat(h) * k.p;
  out.y = s.y + h * k.y;
}

// One RK4 step from s with k1 already holding the derivative at s (spool entry included).
template <int N, bool kLeak>
SHAKELAB_HOT_INLINE void rk4_c(const PlantModel& m, const StepConsts& c, Compact<N>& s,
                               const Compact<N>& k1, double h_s) noexcept {
  Compact<N> t, k2, k3, k4;
  add_scaled_c<N>(s, 0.5 * h_s, k1, t);
  derivative_c<N, kLeak>(m, c, t, k2);
  add_scaled_c<N>(s, 0.5 * h_s, k2, t);
  derivative_c<N, kLeak>(m, c, t, k3);
  add_scaled_c<N>(s, h_s, k3, t);
  derivative_c<N, kLeak>(m, c, t, k4);
  const double w = h_s / 6.0;
  const Pair wp = splat(w), two = splat(2.0);
  for (int i = 0; i < Compact<N>::kPairs; ++i) {
    s.x[i] = s.x[i] + wp * (k1.x[i] + two * (k2.x[i] + k3.x[i]) + k4.x[i]);
    s.v[i] = s.v[i] + wp * (k1.v[i] + two * (k2.v[i] + k3.v[i]) + k4.v[i]);
  }
  s.p = s.p + wp * (k1.p + two * (k2.p + k3.p) + k4.p);
  s.y += w * (k1.y + 2.0 * (k2.y + k3.y) + k4.y);
}

template <int N>
SHAKELAB_HOT_INLINE void constrain_c(const PlantModel& m, Compact<N>& c) noexcept {
  // Same rules as apply_constraints().
  c.p = Pair{std::max(c.p[0], m.cavitation_pa), std::max(c.p[1], m.cavitation_pa)};
  const double x0 = c.x[0][0];
  if (x0 > m.backstop_m) {
    c.x[0][0] = m.backstop_m;
    c.v[0][0] = std::min(c.v[0][0], 0.0);
  } else if (x0 < -m.backstop_m) {
    c.x[0][0] = -m.backstop_m;
    c.v[0][0] = std::max(c.v[0][0], 0.0);
  }
}

// The step with the derivative at the start state supplied (d) and returned at the end state.
// The first RK4 stage of a step is the derivative at its start state; everything in it but the
// spool rate is independent of the valve input, so the end-of-step evaluation the sensors need
// anyway (the measured acceleration) doubles as the next step's first stage (FSAL).
template <int N, bool kLeak>
SHAKELAB_HOT_INLINE void step_cached_n(const PlantModel& m, PlantState& s, double u, int n,
                                       PlantStateDerivative& d) noexcept {
  const StepConsts c = step_consts(m, u);
  Compact<N> st, k1;
  load<N>(s, st);
  load<N>(d, k1);
  k1.y = (c.spool_target_rate - st.y) * m.inv_spool_tau_1_s;  // Eq 1 with this step's input
  if (n == 1) {
    rk4_c<N, kLeak>(m, c, st, k1, m.dt_s);
  } else {
    const double h = m.dt_s / n;
    for (int i = 0; i < n; ++i) {
      if (i > 0) derivative_c<N, kLeak>(m, c, st, k1);
      rk4_c<N, kLeak>(m, c, st, k1, h);
      constrain_c<N>(m, st);
    }
  }
  constrain_c<N>(m, st);
  store<N>(st, s);
  derivative_c<N, kLeak>(m, c, st, k1);
  store<N>(k1, d);
}

template <int N, bool kLeak>
inline PlantStateDerivative derivative_n(const PlantModel& m, const PlantState& s,
                                         double u_v) noexcept {
  const StepConsts c = step_consts(m, u_v);
  Compact<N> cs, cd;
  load<N>(s, cs);
  derivative_c<N, kLeak>(m, c, cs, cd);
  PlantStateDerivative d;  // entries beyond the model's dof stay zero
  store<N>(cd, d);
  return d;
}

inline bool has_leakage(const PlantModel& m) noexcept {
  return m.leak_cross != 0.0 || m.leak_b1 != 0.0 || m.leak_b2 != 0.0;
}

// The hot path is instantiated per dof (1..kMaxDof) so the small matrix products unroll, and
// with or without leakage (all three coefficients zero is the paper's case).
template <template <int, bool> class F, typename... Args>
inline auto dispatch(const PlantModel& m, Args&&... args) noexcept {
  static_assert(kMaxDof == 9, "extend the dispatch table");
  const bool leak = has_leakage(m);
  switch (m.dof) {
    case 1:
      return leak ? F<1, true>::run(m, args...) : F<1, false>::run(m, args...);
    case 2:
      return leak ? F<2, true>::run(m, args...) : F<2, false>::run(m, args...);
    case 3:
      return leak ? F<3, true>::run(m, args...) : F<3, false>::run(m, args...);
    case 4:
      return leak ? F<4, true>::run(m, args...) : F<4, false>::run(m, args...);
    case 5:
      return leak ? F<5, true>::run(m, args...) : F<5, false>::run(m, args...);
    case 6:
      return leak ? F<6, true>::run(m, args...) : F<6, false>::run(m, args...);
    case 7:
      return leak ? F<7, true>::run(m, args...) : F<7, false>::run(m, args...);
    case 8:
      return leak ? F<8, true>::run(m, args...) : F<8, false>::run(m, args...);
    default:
      return leak ? F<9, true>::run(m, args...) : F<9, false>::run(m, args...);
  }
}

template <int N, bool kLeak>
struct DerivOp {
  static PlantStateDerivative run(const PlantModel& m, const PlantState& s, double u) noexcept {
    return derivative_n<N, kLeak>(m, s, u);
  }
};
template <int N, bool kLeak>
struct StepCachedOp {
  static void run(const PlantModel& m, PlantState& s, double u, int n,
                  PlantStateDerivative& d) noexcept {
    step_cached_n<N, kLeak>(m, s, u, n, d);
  }
};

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
    f.q1_m3_s = gy * orifice_root_inline(m.supply_pa - s.p1_pa, pt2);
    f.q2_m3_s = gy * orifice_root_inline(s.p2_pa - m.return_pa, pt2);
  } else {
    // y < 0: chamber 1 -> return, supply -> chamber 2. model.md: the printed sgn(P1-Ps) is a
    // typo; the paper's own F1- (Eq 16) uses P1-PR. With y < 0 both flows are negative in
    // normal operation (Q1 leaves chamber 1, Q2 "out of chamber 2" is negative = inflow).
    f.q1_m3_s = gy * orifice_root_inline(s.p1_pa - m.return_pa, pt2);
    f.q2_m3_s = gy * orifice_root_inline(m.supply_pa - s.p2_pa, pt2);
  }
  // Laminar leakage, Eqs 6-7 (coefficients default to 0).
  f.q12_m3_s = m.leak_cross * (s.p1_pa - s.p2_pa);
  f.q1b_m3_s = m.leak_b1 * (s.p1_pa - m.bearing1_pa);
  f.q2b_m3_s = m.leak_b2 * (s.p2_pa - m.bearing2_pa);
  return f;
}

double end_stop_force_n(const PlantModel& m, double x_m, double v_m_s) noexcept {
  return end_stop_force_inline(m, x_m, v_m_s);
}

PlantStateDerivative derivative(const PlantModel& m, const PlantState& s, double u_v) noexcept {
  return dispatch<DerivOp>(m, s, u_v);
}

int substeps_needed(const PlantModel& m, const PlantState& s, double u_v) noexcept {
  // The spool moves little within a step (tau = 10 ms); bound |y| by the larger of its
  // present value and its target.
  const double y_bound = std::max(std::abs(s.spool_m), std::abs(m.spool_gain_m_v * u_v));
  const double x = s.x_m[0];
  const double v_min = std::min(m.v0_m3 + m.area_m2 * x, m.v0_m3 - m.area_m2 * x);
  const double slope = m.flow_gain * y_bound * m.orifice_max_slope + m.leak_cross * 2.0 +
                       std::max(m.leak_b1, m.leak_b2);
  const double v_div = std::max(v_min, 1e-12);
  const double rate = m.bulk_modulus_pa * slope;
  int hyd = 1;
  // dt lambda / 2 <= 0.95 (lambda = rate / v_div) without the division: then the rounded
  // quotient below is < 1 as well and ceil() gives 1, so skipping it decides as it would.
  if (!(m.dt_s * rate <= 1.9 * v_div)) {
    const double needed = std::ceil(m.dt_s * (rate / v_div) / 2.0);
    constexpr int kMaxSubsteps = 512;
    hyd = needed < 1.0 ? 1 : (needed > kMaxSubsteps ? kMaxSubsteps : static_cast<int>(needed));
  }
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
  PlantStateDerivative d = derivative(m, s, 0.0);
  step(m, s, u_v, d);
}

void step(const PlantModel& m, PlantState& s, double u_v, PlantStateDerivative& d) noexcept {
  const double u = std::clamp(u_v, -m.valve_limit_v, m.valve_limit_v);
  const int n = substeps_needed(m, s, u);
  dispatch<StepCachedOp>(m, s, u, n, d);
}

}  // namespace shakelab::plant

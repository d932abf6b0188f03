#include "engine/plant/dynamics.hpp"

#include <algorithm>
#include <cmath>

namespace shakelab::plant {

double orifice_root(double dp_pa, double transition_pa) noexcept {
  // Turbulent orifice sgn(dp) sqrt|dp| (Eqs 2-3), exact for |dp| >= p_tr; inside, the odd
  // polynomial (dp/sqrt(p_tr)) (5/4 - (dp/p_tr)^2/4), which matches value and slope at
  // +-p_tr (C1) and has the finite slope 1.25/sqrt(p_tr) at dp = 0 instead of sqrt's infinite
  // one (a laminar transition, as hydraulic simulators use). One sqrt per call.
  const double a = std::abs(dp_pa);
  if (a >= transition_pa) return std::copysign(std::sqrt(a), dp_pa);
  const double r = dp_pa / transition_pa;
  return dp_pa / std::sqrt(transition_pa) * (1.25 - 0.25 * r * r);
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

double end_stop_force_n(const PlantModel& m, double x_m, double v_m_s) noexcept {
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
  f += end_stop_force_n(m, s.x_m[0], v);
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

template <int N>
inline PlantState add_scaled(const PlantState& s, double h,
                             const PlantStateDerivative& k) noexcept {
  PlantState out = s;
  for (int i = 0; i < N; ++i) {
    out.x_m[i] += h * k.x_m[i];
    out.v_m_s[i] += h * k.v_m_s[i];
  }
  out.p1_pa += h * k.p1_pa;
  out.p2_pa += h * k.p2_pa;
  out.spool_m += h * k.spool_m;
  return out;
}

template <int N>
inline void rk4_n(const PlantModel& m, PlantState& s, double u_v, double h_s) noexcept {
  const PlantStateDerivative k1 = derivative_n<N>(m, s, u_v);
  const PlantStateDerivative k2 = derivative_n<N>(m, add_scaled<N>(s, 0.5 * h_s, k1), u_v);
  const PlantStateDerivative k3 = derivative_n<N>(m, add_scaled<N>(s, 0.5 * h_s, k2), u_v);
  const PlantStateDerivative k4 = derivative_n<N>(m, add_scaled<N>(s, h_s, k3), u_v);
  const double w = h_s / 6.0;
  for (int i = 0; i < N; ++i) {
    s.x_m[i] += w * (k1.x_m[i] + 2.0 * (k2.x_m[i] + k3.x_m[i]) + k4.x_m[i]);
    s.v_m_s[i] += w * (k1.v_m_s[i] + 2.0 * (k2.v_m_s[i] + k3.v_m_s[i]) + k4.v_m_s[i]);
  }
  s.p1_pa += w * (k1.p1_pa + 2.0 * (k2.p1_pa + k3.p1_pa) + k4.p1_pa);
  s.p2_pa += w * (k1.p2_pa + 2.0 * (k2.p2_pa + k3.p2_pa) + k4.p2_pa);
  s.spool_m += w * (k1.spool_m + 2.0 * (k2.spool_m + k3.spool_m) + k4.spool_m);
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
struct Rk4Op {
  static void run(const PlantModel& m, PlantState& s, double u, double h) noexcept {
    rk4_n<N>(m, s, u, h);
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

}  // namespace shakelab::plant

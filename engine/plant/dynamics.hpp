#pragma once
/// @file The pure physics of the plant: derivative (Eqs 1-9) and the fixed-step integrator.
/// Everything here is noexcept, allocation-free and lock-free: RT-safe.
#include "engine/plant/plant_model.hpp"
#include "engine/plant/plant_state.hpp"

namespace shakelab::plant {

/// Servovalve flows of Eqs 2-3 (Q1 into chamber 1, Q2 out of chamber 2) and leakage of
/// Eqs 6-7, m^3/s.
struct ChamberFlows {
  double q1_m3_s = 0.0;
  double q2_m3_s = 0.0;
  double q12_m3_s = 0.0;  ///< chamber 1 -> chamber 2 across the piston
  double q1b_m3_s = 0.0;  ///< chamber 1 -> its bearing
  double q2b_m3_s = 0.0;  ///< chamber 2 -> its bearing
};

/// Regularised sgn(dp)*sqrt|dp| of the orifice law: exact for |dp| >= p_tr, inside a C1 odd
/// cubic with slope 1.25/sqrt(p_tr) at 0.
[[nodiscard]] double orifice_root(double dp_pa, double transition_pa) noexcept;

/// Flows at a state (Eqs 2-3 with the y < 0 branch corrected as in model.md, Eqs 6-7).
[[nodiscard]] ChamberFlows chamber_flows(const PlantModel& m, const PlantState& s) noexcept;

/// Force of the end-stop buffer on the table, N (zero inside the free stroke).
[[nodiscard]] double end_stop_force_n(const PlantModel& m, double x_m, double v_m_s) noexcept;

/// Time derivative of the state for a valve input u_v (already saturated), Eqs 1-9. Entries
/// beyond the model's dof are zero; v_m_s[0] is the table acceleration, which the valve input
/// does not enter (so it is also the measured acceleration at that state).
[[nodiscard]] PlantStateDerivative derivative(const PlantModel& m, const PlantState& s,
                                              double u_v) noexcept;

/// RK4 substeps the hydraulic stiffness at this state requires for one m.dt_s (>= 1).
/// The orifice law's slope is bounded by 1.25 p_tr^-1/2, so the chamber-pressure eigenvalue is
/// at most beta (g |y| 1.25 p_tr^-1/2 + leakage) / V; RK4 stays inside its real-axis stability
/// limit (2.78) if h * lambda <= 2.
[[nodiscard]] int substeps_needed(const PlantModel& m, const PlantState& s, double u_v) noexcept;

/// Physical limits applied after a step: cavitation floor on P1, P2 and the hard stroke clamp.
void apply_constraints(const PlantModel& m, PlantState& s) noexcept;

/// The plant's physical step over m.dt_s with u_v held (saturated here to the valve limit):
/// as many classical RK4 substeps as substeps_needed(), each followed by apply_constraints().
/// The reference it is tested against, bit for bit, is the textbook RK4 on the readable
/// derivative in tests/engine/plant/baseline_plant.hpp.
void step(const PlantModel& m, PlantState& s, double u_v) noexcept;

/// step() reusing the derivative at the start state (FSAL): every entry of the first RK4 stage
/// except the spool rate is independent of u_v, so the derivative a caller evaluates at the end
/// of one step (for the measured acceleration) serves as the next step's first stage.
/// On entry `d` must be derivative(m, s, any input) at the current `s` (its spool_m entry is
/// ignored); on exit it is derivative(m, s, u_v) at the new state (after the constraints).
/// Same result as step(m, s, u_v), bit for bit, with one derivative evaluation fewer per step
/// than step() followed by accelerations(). RT-safe.
void step(const PlantModel& m, PlantState& s, double u_v, PlantStateDerivative& d) noexcept;

/// Pressure force (P1 - P2) Aw, N.
[[nodiscard]] inline double pressure_force_n(const PlantModel& m, const PlantState& s) noexcept {
  return (s.p1_pa - s.p2_pa) * m.area_m2;
}

}  // namespace shakelab::plant

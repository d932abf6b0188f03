#pragma once
/// @file The plant linearised about rest at mid-stroke (x = 0, P1 = P2 = (Ps+PR)/2, y = 0):
/// the actuator rows of Eq 23 coupled with the structure of Eq 9, and the analytical
/// frequency responses it implies. Not real-time (allocates); for tests, identification
/// checks and reports.
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "engine/plant/plant_params.hpp"

namespace shakelab::plant {

/// z' = A z + B u, with z = [x_0..x_{n-1}, v_0..v_{n-1}, dP, y] (dof n = storeys + 1,
/// dP = P1 - P2 in Pa, y spool in m) and u the servovalve voltage. Outputs are rows of A
/// (accelerations do not depend on u directly).
///
/// Rows (Eq 23 with Eq 9):
///   M v' = -(C + Cp e0 e0^T) v - K x + e0 Aw dP
///   dP'  = -2 beta Aw / v0 * v_0 + 2 g beta sqrt((Ps-PR)/2) / v0 * y - beta/v0 (2 Cl12 + Cb) dP
///   y'   = -y / tau + C_sp / tau * u
/// Cb = (C1B + C2B)/2: with unequal bearing leakage P1 + P2 would couple in, which this
/// linearisation neglects (leakage defaults to 0).
struct LinearModel {
  int dof = 3;
  Eigen::MatrixXd a;  ///< (2 dof + 2) square
  Eigen::VectorXd b;  ///< valve voltage input
  [[nodiscard]] int position(int i) const { return i; }
  [[nodiscard]] int velocity(int i) const { return dof + i; }
  [[nodiscard]] int pressure_difference() const { return 2 * dof; }
  [[nodiscard]] int spool() const { return 2 * dof + 1; }
};

/// Throws std::invalid_argument on bad parameters.
[[nodiscard]] LinearModel linearize_mid_stroke(const PlantParams& params);

/// Eigenvalues of A, rad/s.
[[nodiscard]] Eigen::VectorXcd eigenvalues(const LinearModel& lin);

/// Accelerance AF(jw) = table acceleration / pressure force (P1-P2) Aw, (m/s^2)/N, of the
/// table + building with rod friction Cp (the mechanical part of Eq 9). Poles: the free-free
/// modes; zeros: the fixed-base building modes.
[[nodiscard]] std::complex<double> accelerance(const PlantParams& params, double f_hz);
[[nodiscard]] std::vector<std::complex<double>> accelerance(const PlantParams& params,
                                                            const std::vector<double>& f_hz);

/// FRF = AF/(jw): table acceleration over the time derivative of the pressure force,
/// (m/s^2)/(N/s). The paper's IF is its inverse.
[[nodiscard]] std::complex<double> force_rate_frf(const PlantParams& params, double f_hz);
[[nodiscard]] std::vector<std::complex<double>> force_rate_frf(const PlantParams& params,
                                                               const std::vector<double>& f_hz);

/// Table acceleration over servovalve voltage, (m/s^2)/V, of the whole linear model.
[[nodiscard]] std::complex<double> accel_over_voltage(const LinearModel& lin, double f_hz);
[[nodiscard]] std::vector<std::complex<double>> accel_over_voltage(const LinearModel& lin,
                                                                   const std::vector<double>& f_hz);

/// Any state over voltage: entry `index` of (jw I - A)^-1 B.
[[nodiscard]] std::complex<double> state_over_voltage(const LinearModel& lin, int index,
                                                      double f_hz);

/// Hydraulic (oil-column) stiffness at mid-stroke, 2 beta Aw^2 / v0, N/m.
[[nodiscard]] double hydraulic_stiffness_n_m(const PlantParams& params);
/// Oil-column frequency with everything moving rigidly: sqrt(k_h / m_total) / 2pi, Hz.
[[nodiscard]] double oil_column_frequency_hz(const PlantParams& params);
/// Natural frequencies of the building on a fixed base, ascending, Hz (storeys entries).
[[nodiscard]] std::vector<double> fixed_base_modes_hz(const PlantParams& params);
/// Natural frequencies of the free table + building, ascending (first is 0), Hz.
[[nodiscard]] std::vector<double> free_free_modes_hz(const PlantParams& params);
/// Natural frequencies with the actuator locked (table on the oil spring k_h), Hz.
[[nodiscard]] std::vector<double> locked_actuator_modes_hz(const PlantParams& params);
/// No-load valve velocity gain at mid-stroke: C_sp g sqrt((Ps-PR)/2) / Aw, (m/s)/V.
[[nodiscard]] double valve_velocity_gain_m_s_v(const PlantParams& params);

}  // namespace shakelab::plant

#pragma once
/// @file PlantModel: PlantParams turned into the precomputed numbers the derivative needs
/// (mass-matrix inverse products, modal damping matrix, flow gain, end-stop contact). Built
/// once, outside the real-time loop; read-only afterwards.
#include <array>

#include <Eigen/Dense>

#include "engine/plant/plant_params.hpp"
#include "engine/plant/plant_state.hpp"

namespace shakelab::plant {

/// Mass, damping and stiffness matrices of table + building (Eq 9), dof = storeys + 1.
/// mass(0,0) = Mt + mp. damping is the structure's modal damping only (no Cp, which acts
/// on the table through the actuator force): C = M Phi diag(0, 2 z w_2, ...) Phi^T M with
/// mass-normalised Phi, the rigid-body mode undamped, so C * [1..1] = 0.
struct StructureMatrices {
  Eigen::MatrixXd mass;
  Eigen::MatrixXd damping;
  Eigen::MatrixXd stiffness;
};

/// Throws std::invalid_argument on non-physical parameters (offending values in the message).
[[nodiscard]] StructureMatrices build_structure(const PlantParams& params);

/// Rows of Eq 9 taken two at a time by the integrator (dynamics.cpp), rounded up.
inline constexpr int kMaxDofPairs = (kMaxDof + 1) / 2;

/// Precomputed plant. Plain data; copying is cheap and allocation-free.
struct PlantModel {
  int dof = 3;  ///< storeys + 1
  /// M^-1 K and M^-1 C, row-major dof x dof in the top-left of kMaxDof x kMaxDof.
  std::array<double, kMaxDof * kMaxDof> minv_k{};
  std::array<double, kMaxDof * kMaxDof> minv_c{};
  /// The same entries column by column in pairs of rows, the layout the integrator reads:
  /// rows 2p, 2p+1 of column j at [(j * kMaxDofPairs + p) * 2 + 0, 1]; zero where a row is
  /// beyond dof.
  alignas(16) std::array<double, 2 * kMaxDofPairs * kMaxDof> minv_k_cols{};
  alignas(16) std::array<double, 2 * kMaxDofPairs * kMaxDof> minv_c_cols{};
  double inv_table_mass_1_kg = 0.0;  ///< 1 / (Mt + mp)

  // Hydraulics (Eqs 1-8).
  double area_m2 = 0.0;
  double bulk_modulus_pa = 0.0;
  double flow_gain = 0.0;  ///< g = Cd K_sp sqrt(2/rho), m^3/s per m of spool per sqrt(Pa)
  double supply_pa = 0.0;
  double return_pa = 0.0;
  double v0_m3 = 0.0;
  double rod_damping_ns_m = 0.0;
  double rod_mass_kg = 0.0;
  double spool_tau_s = 0.0;
  double inv_spool_tau_1_s = 0.0;
  double spool_gain_m_v = 0.0;
  double valve_limit_v = 0.0;
  double leak_cross = 0.0;
  double leak_b1 = 0.0;
  double leak_b2 = 0.0;
  double bearing1_pa = 0.0;
  double bearing2_pa = 0.0;
  double orifice_transition_pa = 0.0;  ///< p_tr
  double orifice_max_slope = 0.0;      ///< 1.25 / sqrt(p_tr), largest slope of orifice_root
  double cavitation_pa = 0.0;

  // Rail friction (Coulomb, smoothed).
  double rail_friction_n = 0.0;
  double rail_friction_v_sq = 0.0;  ///< v_s^2

  // Stroke end stops. The geometric stop, where a chamber volume would vanish, is at
  // |x| = v0/Aw. A stiff buffer (spring + damper, pushing only) engages contact_start_m
  // before it; a hard clamp at backstop_m (1 mm short of the geometric stop) guarantees the
  // chamber volumes stay positive even if the buffer were overrun.
  double end_stop_m = 0.0;
  double contact_start_m = 0.0;
  double contact_stiffness_n_m = 0.0;
  double contact_damping_ns_m = 0.0;
  double backstop_m = 0.0;

  double dt_s = 1e-4;
  /// RK4 substeps per dt needed by the stiffest mechanical mode (1 for Table 1).
  int mech_substeps = 1;
};

/// Buffer engagement distance before the geometric stop, m.
inline constexpr double kEndStopBufferM = 5e-3;
/// Hard clamp distance before the geometric stop, m.
inline constexpr double kEndStopBackstopGapM = 1e-3;

/// Builds the model. Throws std::invalid_argument on non-physical parameters.
[[nodiscard]] PlantModel make_plant_model(const PlantParams& params);

/// The state at rest at mid-stroke: everything zero, P1 = P2 = (Ps + PR)/2 (= Ps/2 for PR = 0;
/// the matched-orifice null point, where the linearised model of Eq 23 is taken).
[[nodiscard]] PlantState rest_state(const PlantModel& model) noexcept;

}  // namespace shakelab::plant

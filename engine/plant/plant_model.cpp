#include "engine/plant/plant_model.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shakelab::plant {
namespace {

void require(bool ok, const char* name, double value, const char* rule) {
  if (ok) return;
  std::ostringstream msg;
  msg << "plant parameter " << name << " = " << value << " is invalid: must be " << rule;
  throw std::invalid_argument(msg.str());
}

// Buffer natural frequency on the table mass. 3000 rad/s keeps the penetration of a table
// arriving at 2.3 m/s (full valve opening, no load) below 0.8 mm, well inside the 5 mm
// buffer, and is 0.3 rad per step at dt = 1e-4 s, well inside RK4's stability region.
constexpr double kContactOmegaRadS = 3000.0;
constexpr double kContactDampingRatio = 0.5;
// RK4 is accurate and stable for omega*h up to about 1 on the oscillatory modes.
constexpr double kMaxOmegaH = 1.0;

void validate(const PlantParams& p) {
  const auto& h = p.hydraulic;
  const auto& s = p.structure;
  require(h.area_m2 > 0, "hydraulic.area_m2", h.area_m2, "> 0");
  require(h.bulk_modulus_pa > 0, "hydraulic.bulk_modulus_pa", h.bulk_modulus_pa, "> 0");
  require(h.discharge_coeff > 0, "hydraulic.discharge_coeff", h.discharge_coeff, "> 0");
  require(h.port_gradient_m > 0, "hydraulic.port_gradient_m", h.port_gradient_m, "> 0");
  require(h.fluid_density_kg_m3 > 0, "hydraulic.fluid_density_kg_m3", h.fluid_density_kg_m3, "> 0");
  require(h.supply_pressure_pa > h.return_pressure_pa, "hydraulic.supply_pressure_pa",
          h.supply_pressure_pa, "> return_pressure_pa");
  require(h.chamber_volume_m3 > 0, "hydraulic.chamber_volume_m3", h.chamber_volume_m3, "> 0");
  require(h.chamber_volume_m3 / h.area_m2 > kEndStopBufferM + 1e-3, "hydraulic.chamber_volume_m3",
          h.chamber_volume_m3, "large enough for a half stroke v0/Aw above 6 mm");
  require(h.rod_damping_ns_m >= 0, "hydraulic.rod_damping_ns_m", h.rod_damping_ns_m, ">= 0");
  require(h.rod_mass_kg >= 0, "hydraulic.rod_mass_kg", h.rod_mass_kg, ">= 0");
  require(h.spool_time_constant_s > 0, "hydraulic.spool_time_constant_s", h.spool_time_constant_s,
          "> 0");
  require(h.spool_gain_m_v > 0, "hydraulic.spool_gain_m_v", h.spool_gain_m_v, "> 0");
  require(h.valve_input_limit_v > 0, "hydraulic.valve_input_limit_v", h.valve_input_limit_v, "> 0");
  require(h.leak_cross_m3_s_pa >= 0, "hydraulic.leak_cross_m3_s_pa", h.leak_cross_m3_s_pa, ">= 0");
  require(h.leak_bearing1_m3_s_pa >= 0, "hydraulic.leak_bearing1_m3_s_pa", h.leak_bearing1_m3_s_pa,
          ">= 0");
  require(h.leak_bearing2_m3_s_pa >= 0, "hydraulic.leak_bearing2_m3_s_pa", h.leak_bearing2_m3_s_pa,
          ">= 0");
  require(h.orifice_transition_pa > 0, "hydraulic.orifice_transition_pa", h.orifice_transition_pa,
          "> 0");
  require(h.cavitation_pressure_pa <= h.return_pressure_pa, "hydraulic.cavitation_pressure_pa",
          h.cavitation_pressure_pa, "<= return_pressure_pa");
  require(s.table_mass_kg > 0, "structure.table_mass_kg", s.table_mass_kg, "> 0");
  require(s.storeys >= 0 && s.storeys <= kMaxStoreys, "structure.storeys", s.storeys, "in [0, 8]");
  if (s.storeys > 0) {
    require(s.storey_mass_kg > 0, "structure.storey_mass_kg", s.storey_mass_kg, "> 0");
    require(s.storey_stiffness_n_m > 0, "structure.storey_stiffness_n_m", s.storey_stiffness_n_m,
            "> 0");
  }
  require(s.modal_damping_ratio >= 0 && s.modal_damping_ratio < 1.0,
          "structure.modal_damping_ratio", s.modal_damping_ratio, "in [0, 1)");
  require(s.rail_friction_n >= 0, "structure.rail_friction_n", s.rail_friction_n, ">= 0");
  require(s.rail_friction_velocity_m_s > 0, "structure.rail_friction_velocity_m_s",
          s.rail_friction_velocity_m_s, "> 0");
  require(p.dt_s > 0 && p.dt_s <= 1e-2, "dt_s", p.dt_s, "in (0, 0.01]");
}

}  // namespace

StructureMatrices build_structure(const PlantParams& params) {
  validate(params);
  const auto& s = params.structure;
  const int n = s.storeys + 1;
  StructureMatrices out;
  out.mass = Eigen::MatrixXd::Zero(n, n);
  out.stiffness = Eigen::MatrixXd::Zero(n, n);
  out.damping = Eigen::MatrixXd::Zero(n, n);
  out.mass(0, 0) = s.table_mass_kg + params.hydraulic.rod_mass_kg;
  for (int i = 1; i < n; ++i) out.mass(i, i) = s.storey_mass_kg;
  // Shear building: spring i joins dof i-1 and dof i (Eq 9 for 2 storeys).
  for (int i = 1; i < n; ++i) {
    const double k = s.storey_stiffness_n_m;
    out.stiffness(i - 1, i - 1) += k;
    out.stiffness(i, i) += k;
    out.stiffness(i - 1, i) -= k;
    out.stiffness(i, i - 1) -= k;
  }
  if (n == 1) return out;
  // Modal damping (Eq 9 text): Phi^T M Phi = I, so C = M Phi diag(2 z w) Phi^T M. The free
  // table + building has exactly one rigid-body mode (eigenvalue 0, the smallest); it gets no
  // damping, so C * [1..1] = 0: the structure's damping does not resist rigid translation.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(out.stiffness, out.mass);
  const Eigen::VectorXd w2 = eig.eigenvalues();
  const Eigen::MatrixXd& phi = eig.eigenvectors();
  Eigen::VectorXd modal = Eigen::VectorXd::Zero(n);
  for (int i = 1; i < n; ++i)
    modal(i) = 2.0 * s.modal_damping_ratio * std::sqrt(std::max(w2(i), 0.0));
  out.damping = out.mass * phi * modal.asDiagonal() * phi.transpose() * out.mass;
  out.damping = 0.5 * (out.damping + out.damping.transpose());
  return out;
}

PlantModel make_plant_model(const PlantParams& params) {
  const StructureMatrices sm = build_structure(params);  // validates
  const auto& h = params.hydraulic;
  const auto& s = params.structure;
  PlantModel m;
  m.dof = s.storeys + 1;
  const int n = m.dof;
  const Eigen::VectorXd minv = sm.mass.diagonal().cwiseInverse();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      m.minv_k[i * kMaxDof + j] = minv(i) * sm.stiffness(i, j);
      m.minv_c[i * kMaxDof + j] = minv(i) * sm.damping(i, j);
      const std::size_t at = static_cast<std::size_t>((j * kMaxDofPairs + i / 2) * 2 + i % 2);
      m.minv_k_cols[at] = m.minv_k[i * kMaxDof + j];
      m.minv_c_cols[at] = m.minv_c[i * kMaxDof + j];
    }
  }
  m.inv_table_mass_1_kg = minv(0);

  m.area_m2 = h.area_m2;
  m.bulk_modulus_pa = h.bulk_modulus_pa;
  m.flow_gain = h.flow_gain();
  m.supply_pa = h.supply_pressure_pa;
  m.return_pa = h.return_pressure_pa;
  m.v0_m3 = h.chamber_volume_m3;
  m.rod_damping_ns_m = h.rod_damping_ns_m;
  m.rod_mass_kg = h.rod_mass_kg;
  m.spool_tau_s = h.spool_time_constant_s;
  m.inv_spool_tau_1_s = 1.0 / h.spool_time_constant_s;
  m.spool_gain_m_v = h.spool_gain_m_v;
  m.valve_limit_v = h.valve_input_limit_v;
  m.leak_cross = h.leak_cross_m3_s_pa;
  m.leak_b1 = h.leak_bearing1_m3_s_pa;
  m.leak_b2 = h.leak_bearing2_m3_s_pa;
  m.bearing1_pa = h.bearing1_pressure_pa;
  m.bearing2_pa = h.bearing2_pressure_pa;
  m.orifice_transition_pa = h.orifice_transition_pa;
  m.orifice_max_slope = 1.25 / std::sqrt(h.orifice_transition_pa);
  m.cavitation_pa = h.cavitation_pressure_pa;

  m.rail_friction_n = s.rail_friction_n;
  m.rail_friction_v_sq = s.rail_friction_velocity_m_s * s.rail_friction_velocity_m_s;

  m.end_stop_m = h.end_stop_m();
  m.contact_start_m = m.end_stop_m - kEndStopBufferM;
  m.backstop_m = m.end_stop_m - kEndStopBackstopGapM;
  const double m_table = sm.mass(0, 0);
  m.contact_stiffness_n_m = m_table * kContactOmegaRadS * kContactOmegaRadS;
  m.contact_damping_ns_m =
      2.0 * kContactDampingRatio * std::sqrt(m.contact_stiffness_n_m * m_table);
  m.dt_s = params.dt_s;

  // Stiffest mechanical mode: building + oil column at the buffer (chambers smallest there)
  // + buffer spring, all on the table dof; plus the damping rates.
  const double v_small = h.area_m2 * (kEndStopBufferM - kEndStopBackstopGapM);
  const double k_oil = h.bulk_modulus_pa * h.area_m2 * h.area_m2 *
                       (1.0 / v_small + 1.0 / (2.0 * h.chamber_volume_m3));
  Eigen::MatrixXd k_all = sm.stiffness;
  k_all(0, 0) += k_oil + m.contact_stiffness_n_m;
  const Eigen::MatrixXd mk = minv.asDiagonal() * k_all;
  const double w_max = std::sqrt(mk.eigenvalues().cwiseAbs().maxCoeff());
  Eigen::MatrixXd c_all = sm.damping;
  c_all(0, 0) += h.rod_damping_ns_m + m.contact_damping_ns_m;
  const double c_rate = (minv.asDiagonal() * c_all).eigenvalues().cwiseAbs().maxCoeff();
  const double rate = std::max(w_max, 0.5 * c_rate);
  m.mech_substeps = std::max(1, static_cast<int>(std::ceil(params.dt_s * rate / kMaxOmegaH)));
  return m;
}

PlantState rest_state(const PlantModel& model) noexcept {
  PlantState s;
  s.p1_pa = s.p2_pa = 0.5 * (model.supply_pa + model.return_pa);
  return s;
}

}  // namespace shakelab::plant

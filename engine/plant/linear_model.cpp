#include "engine/plant/linear_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/plant/plant_model.hpp"

namespace shakelab::plant {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::vector<double> undamped_modes_hz(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k, m, Eigen::EigenvaluesOnly);
  std::vector<double> out;
  for (int i = 0; i < eig.eigenvalues().size(); ++i) {
    out.push_back(std::sqrt(std::max(eig.eigenvalues()(i), 0.0)) / kTwoPi);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

LinearModel linearize_mid_stroke(const PlantParams& params) {
  const StructureMatrices sm = build_structure(params);
  const auto& h = params.hydraulic;
  const int n = params.structure.storeys + 1;
  LinearModel lin;
  lin.dof = n;
  const int nz = 2 * n + 2;
  lin.a = Eigen::MatrixXd::Zero(nz, nz);
  lin.b = Eigen::VectorXd::Zero(nz);
  const Eigen::VectorXd minv = sm.mass.diagonal().cwiseInverse();
  Eigen::MatrixXd c = sm.damping;
  c(0, 0) += h.rod_damping_ns_m;  // Eq 8 rod friction acts on the table dof
  for (int i = 0; i < n; ++i) {
    lin.a(lin.position(i), lin.velocity(i)) = 1.0;
    for (int j = 0; j < n; ++j) {
      lin.a(lin.velocity(i), lin.position(j)) = -minv(i) * sm.stiffness(i, j);
      lin.a(lin.velocity(i), lin.velocity(j)) = -minv(i) * c(i, j);
    }
  }
  lin.a(lin.velocity(0), lin.pressure_difference()) = minv(0) * h.area_m2;
  // Eq 23 row 2: at the matched null both orifices see (Ps-PR)/2; dQ/dP = 0 at y = 0.
  const double beta_v0 = h.bulk_modulus_pa / h.chamber_volume_m3;
  const double kq = h.flow_gain() * std::sqrt(0.5 * (h.supply_pressure_pa - h.return_pressure_pa));
  lin.a(lin.pressure_difference(), lin.velocity(0)) = -2.0 * beta_v0 * h.area_m2;
  lin.a(lin.pressure_difference(), lin.spool()) = 2.0 * beta_v0 * kq;
  const double leak =
      2.0 * h.leak_cross_m3_s_pa + 0.5 * (h.leak_bearing1_m3_s_pa + h.leak_bearing2_m3_s_pa);
  lin.a(lin.pressure_difference(), lin.pressure_difference()) = -beta_v0 * leak;
  // Eq 23 row 3 (Eq 1).
  lin.a(lin.spool(), lin.spool()) = -1.0 / h.spool_time_constant_s;
  lin.b(lin.spool()) = h.spool_gain_m_v / h.spool_time_constant_s;
  return lin;
}

Eigen::VectorXcd eigenvalues(const LinearModel& lin) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(lin.a, false);
  return es.eigenvalues();
}

std::complex<double> accelerance(const PlantParams& params, double f_hz) {
  return accelerance(params, std::vector<double>{f_hz}).front();
}

std::vector<std::complex<double>> accelerance(const PlantParams& params,
                                              const std::vector<double>& f_hz) {
  const StructureMatrices sm = build_structure(params);
  const int n = params.structure.storeys + 1;
  Eigen::MatrixXcd c = sm.damping.cast<std::complex<double>>();
  c(0, 0) += params.hydraulic.rod_damping_ns_m;
  Eigen::VectorXcd e0 = Eigen::VectorXcd::Zero(n);
  e0(0) = 1.0;
  std::vector<std::complex<double>> out;
  out.reserve(f_hz.size());
  for (double f : f_hz) {
    const double w = kTwoPi * f;
    const std::complex<double> jw(0.0, w);
    const Eigen::MatrixXcd z = sm.stiffness.cast<std::complex<double>>() + jw * c -
                               (w * w) * sm.mass.cast<std::complex<double>>();
    const Eigen::VectorXcd x = z.partialPivLu().solve(e0);
    out.push_back(-w * w * x(0));  // a = (jw)^2 x
  }
  return out;
}

std::complex<double> force_rate_frf(const PlantParams& params, double f_hz) {
  return force_rate_frf(params, std::vector<double>{f_hz}).front();
}

std::vector<std::complex<double>> force_rate_frf(const PlantParams& params,
                                                 const std::vector<double>& f_hz) {
  std::vector<std::complex<double>> af = accelerance(params, f_hz);
  for (std::size_t i = 0; i < af.size(); ++i) {
    af[i] /= std::complex<double>(0.0, kTwoPi * f_hz[i]);
  }
  return af;
}

std::complex<double> state_over_voltage(const LinearModel& lin, int index, double f_hz) {
  const int nz = static_cast<int>(lin.a.rows());
  const std::complex<double> jw(0.0, kTwoPi * f_hz);
  const Eigen::MatrixXcd z =
      jw * Eigen::MatrixXcd::Identity(nz, nz) - lin.a.cast<std::complex<double>>();
  const Eigen::VectorXcd x = z.partialPivLu().solve(lin.b.cast<std::complex<double>>());
  return x(index);
}

std::complex<double> accel_over_voltage(const LinearModel& lin, double f_hz) {
  // a_0 = v_0' = jw v_0.
  return std::complex<double>(0.0, kTwoPi * f_hz) * state_over_voltage(lin, lin.velocity(0), f_hz);
}

std::vector<std::complex<double>> accel_over_voltage(const LinearModel& lin,
                                                     const std::vector<double>& f_hz) {
  std::vector<std::complex<double>> out;
  out.reserve(f_hz.size());
  for (double f : f_hz) out.push_back(accel_over_voltage(lin, f));
  return out;
}

double hydraulic_stiffness_n_m(const PlantParams& params) {
  const auto& h = params.hydraulic;
  return 2.0 * h.bulk_modulus_pa * h.area_m2 * h.area_m2 / h.chamber_volume_m3;
}

double oil_column_frequency_hz(const PlantParams& params) {
  const auto& s = params.structure;
  const double m_total =
      s.table_mass_kg + params.hydraulic.rod_mass_kg + s.storeys * s.storey_mass_kg;
  return std::sqrt(hydraulic_stiffness_n_m(params) / m_total) / kTwoPi;
}

std::vector<double> fixed_base_modes_hz(const PlantParams& params) {
  const StructureMatrices sm = build_structure(params);
  const int n = params.structure.storeys;
  if (n == 0) return {};
  return undamped_modes_hz(sm.stiffness.bottomRightCorner(n, n), sm.mass.bottomRightCorner(n, n));
}

std::vector<double> free_free_modes_hz(const PlantParams& params) {
  const StructureMatrices sm = build_structure(params);
  return undamped_modes_hz(sm.stiffness, sm.mass);
}

std::vector<double> locked_actuator_modes_hz(const PlantParams& params) {
  const StructureMatrices sm = build_structure(params);
  Eigen::MatrixXd k = sm.stiffness;
  k(0, 0) += hydraulic_stiffness_n_m(params);
  return undamped_modes_hz(k, sm.mass);
}

double valve_velocity_gain_m_s_v(const PlantParams& params) {
  const auto& h = params.hydraulic;
  return h.spool_gain_m_v * h.flow_gain() *
         std::sqrt(0.5 * (h.supply_pressure_pa - h.return_pressure_pa)) / h.area_m2;
}

}  // namespace shakelab::plant

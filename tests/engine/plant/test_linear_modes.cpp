// The linearised model's natural frequencies against closed-form values and model.md's figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/plant/linear_model.hpp"
#include "engine/plant/plant_model.hpp"

namespace shakelab::plant {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// |lambda| / 2pi of the complex-conjugate pairs of A (upper halves), ascending.
std::vector<double> oscillatory_hz(const LinearModel& lin) {
  const Eigen::VectorXcd ev = eigenvalues(lin);
  std::vector<double> f;
  for (int i = 0; i < ev.size(); ++i) {
    if (ev(i).imag() > 1e-6) f.push_back(std::abs(ev(i)) / kTwoPi);
  }
  std::sort(f.begin(), f.end());
  return f;
}

TEST(PlantLinearModes, OilColumnOfRigidLoadFromEigenvalues) {
  // Rigid load: no storeys, all 5080 kg on the table dof.
  PlantParams p;
  p.structure.storeys = 0;
  p.structure.table_mass_kg = 5000.0;
  const double analytic_hz = std::sqrt(2.0 * 1.5e9 * 5.9e-3 * 5.9e-3 / (8.86e-4 * 5080.0)) / kTwoPi;
  const std::vector<double> f = oscillatory_hz(linearize_mid_stroke(p));
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0], analytic_hz, 0.01 * analytic_hz);                      // issue 3: within 1 %
  EXPECT_NEAR(oil_column_frequency_hz(PlantParams{}), 24.2, 0.01 * 24.2);  // model.md
  EXPECT_NEAR(hydraulic_stiffness_n_m(PlantParams{}), 1.179e8, 0.001 * 1.179e8);
}

TEST(PlantLinearModes, TableAndRodAloneOilColumn) {
  PlantParams p;
  p.structure.storeys = 0;  // 3080 kg: model.md gives 31.1 Hz
  const std::vector<double> f = oscillatory_hz(linearize_mid_stroke(p));
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0], 31.1, 0.005 * 31.1);
}

TEST(PlantLinearModes, FixedBaseBuildingModes) {
  // Closed form of a two-storey uniform shear building: w^2 = (K/Ms)(3 -+ sqrt 5)/2.
  const PlantParams p;
  const double k_m = 3.9478e6 / 1000.0;
  const double f1 = std::sqrt(k_m * (3.0 - std::sqrt(5.0)) / 2.0) / kTwoPi;
  const double f2 = std::sqrt(k_m * (3.0 + std::sqrt(5.0)) / 2.0) / kTwoPi;
  const std::vector<double> f = fixed_base_modes_hz(p);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0], 6.18, 0.005 * 6.18);
  EXPECT_NEAR(f[1], 16.18, 0.005 * 16.18);
  EXPECT_NEAR(f[0], f1, 1e-9 * f1);
  EXPECT_NEAR(f[1], f2, 1e-9 * f2);
}

TEST(PlantLinearModes, FreeFreeAndLockedModes) {
  const PlantParams p;
  const std::vector<double> ff = free_free_modes_hz(p);
  ASSERT_EQ(ff.size(), 3u);
  EXPECT_NEAR(ff[0], 0.0, 1e-3);
  EXPECT_NEAR(ff[1], 7.79, 0.005 * 7.79);
  EXPECT_NEAR(ff[2], 16.49, 0.005 * 16.49);
  const std::vector<double> lk = locked_actuator_modes_hz(p);
  ASSERT_EQ(lk.size(), 3u);
  EXPECT_NEAR(lk[0], 6.10, 0.005 * 6.10);
  EXPECT_NEAR(lk[1], 16.08, 0.005 * 16.08);
  EXPECT_NEAR(lk[2], 31.7, 0.005 * 31.7);
  // The full linear model (spool decoupled at y = 0 in the homogeneous problem) has these
  // as its lightly damped poles; damping moves |lambda| by < 0.5 %.
  const std::vector<double> f = oscillatory_hz(linearize_mid_stroke(p));
  ASSERT_EQ(f.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[i], lk[i], 0.005 * lk[i]) << "mode " << i;
}

TEST(PlantLinearModes, ValveVelocityGain) {
  EXPECT_NEAR(valve_velocity_gain_m_s_v(PlantParams{}), 0.226, 0.005 * 0.226);  // model.md
}

TEST(PlantLinearModes, AccelerancePolesAndZeros) {
  // Without damping AF vanishes at the fixed-base modes (the building absorbs the force) and
  // blows up at the free-free modes.
  PlantParams p;
  p.structure.modal_damping_ratio = 0.0;
  p.hydraulic.rod_damping_ns_m = 0.0;
  const std::vector<double> zeros = fixed_base_modes_hz(p);
  const std::vector<double> poles = free_free_modes_hz(p);
  const double ref = std::abs(accelerance(p, 3.0));
  for (double f : zeros) EXPECT_LT(std::abs(accelerance(p, f)), 1e-6 * ref) << f;
  for (int i = 1; i < 3; ++i) {
    EXPECT_GT(std::abs(accelerance(p, poles[i] * (1 + 1e-7))), 1e4 * ref) << poles[i];
  }
  // Far above the modes the building decouples: AF -> 1 / (Mt + mp).
  EXPECT_NEAR(std::abs(accelerance(p, 2000.0)), 1.0 / 3080.0, 1e-3 / 3080.0);
}

TEST(PlantLinearModes, RigidLoadAccelleranceClosedForm) {
  // m a = F - Cp v  ->  AF = jw / (jw m + Cp); FRF = AF / jw = 1 / (jw m + Cp).
  PlantParams p;
  p.structure.storeys = 0;
  for (double f : {0.5, 5.0, 50.0}) {
    const std::complex<double> jw(0.0, kTwoPi * f);
    const std::complex<double> expect = jw / (jw * 3080.0 + 1000.0);
    EXPECT_LT(std::abs(accelerance(p, f) - expect), 1e-12 * std::abs(expect)) << f;
    EXPECT_LT(std::abs(force_rate_frf(p, f) - expect / jw), 1e-12 * std::abs(expect / jw)) << f;
  }
}

}  // namespace
}  // namespace shakelab::plant

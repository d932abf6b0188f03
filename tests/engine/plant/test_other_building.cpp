// A different building is a parameter change, not a code change: storeys, masses, stiffness
// and damping from PlantParams move the modes as the closed forms predict, and the nonlinear
// simulator follows the linear model of that building.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/plant/linear_model.hpp"
#include "engine/plant/plant_model.hpp"
#include "plant_test_support.hpp"

namespace shakelab::plant {
namespace {

constexpr double kPi = std::numbers::pi;

PlantParams building(int storeys, double ms, double k, double zeta) {
  PlantParams p;
  p.structure.storeys = storeys;
  p.structure.storey_mass_kg = ms;
  p.structure.storey_stiffness_n_m = k;
  p.structure.modal_damping_ratio = zeta;
  return p;
}

TEST(PlantOtherBuilding, FixedBaseModesFollowUniformShearBuildingClosedForm) {
  // Uniform n-storey shear building on a fixed base: w_r = 2 sqrt(K/m) sin((2r-1) pi/(2(2n+1))).
  for (int n : {1, 3, 5, 8}) {
    const PlantParams p = building(n, 600.0, 2.5e6, 0.02);
    const std::vector<double> f = fixed_base_modes_hz(p);
    ASSERT_EQ(static_cast<int>(f.size()), n);
    for (int r = 1; r <= n; ++r) {
      const double w =
          2.0 * std::sqrt(2.5e6 / 600.0) * std::sin((2 * r - 1) * kPi / (2 * (2 * n + 1)));
      EXPECT_NEAR(f[r - 1], w / (2 * kPi), 1e-9 * w) << n << " storeys, mode " << r;
    }
  }
}

TEST(PlantOtherBuilding, ModalDampingRatioIsTheConfiguredOne) {
  const PlantParams p = building(3, 600.0, 2.5e6, 0.02);
  const StructureMatrices sm = build_structure(p);
  const int n = 4;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  const Eigen::MatrixXd minv = sm.mass.inverse();
  a.topRightCorner(n, n).setIdentity();
  a.bottomLeftCorner(n, n) = -minv * sm.stiffness;
  a.bottomRightCorner(n, n) = -minv * sm.damping;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  int flexible = 0;
  for (int i = 0; i < ev.size(); ++i) {
    if (std::abs(ev(i)) < 1e-6) continue;
    EXPECT_NEAR(-ev(i).real() / std::abs(ev(i)), 0.02, 1e-9);
    ++flexible;
  }
  EXPECT_EQ(flexible, 2 * (n - 1));
}

TEST(PlantOtherBuilding, NonlinearSimulatorFollowsTheNewBuilding) {
  // One storey of 2000 kg on K = 8e6 N/m: fixed-base mode sqrt(K/m)/2pi = 10.07 Hz, free-free
  // mode 12.9 Hz. At 8, 15 and 30 Hz the new building's a/u differs from Table 1's by 15-26 %;
  // the simulator's sine response must equal the new linear model (0.5 %, 0.5 deg).
  const PlantParams p = building(1, 2000.0, 8e6, 0.05);
  const std::vector<double> f0 = fixed_base_modes_hz(p);
  ASSERT_EQ(f0.size(), 1u);
  EXPECT_NEAR(f0[0], std::sqrt(8e6 / 2000.0) / (2 * kPi), 1e-9);
  const LinearModel lin = linearize_mid_stroke(p);
  const LinearModel lin_table1 = linearize_mid_stroke(PlantParams{});
  for (double f : {8.0, 15.0, 30.0}) {
    const auto r = testing::sine_response(p, f, 5e-3, 0.5, 2.5, 1.0);
    const std::complex<double> g = r.a / r.u;
    const std::complex<double> g_lin = accel_over_voltage(lin, f);
    EXPECT_NEAR(std::abs(g / g_lin), 1.0, 0.005) << f;
    EXPECT_NEAR(std::arg(g / g_lin) * 180 / kPi, 0.0, 0.5) << f;
    EXPECT_GT(std::abs(std::abs(g / accel_over_voltage(lin_table1, f)) - 1.0), 0.1) << f;
  }
}

}  // namespace
}  // namespace shakelab::plant

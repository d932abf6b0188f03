// Eq 9's damping matrix: 5 % modal damping of the flexible modes, none on the rigid-body mode.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/plant/plant_model.hpp"

namespace shakelab::plant {
namespace {

TEST(PlantStructure, ModalDampingOnFlexibleModesOnly) {
  // C [1 1 1] = 0 (rigid mode undamped) and every flexible mode of M, C, K has zeta = 5 %.
  const PlantParams p;
  const StructureMatrices sm = build_structure(p);
  const Eigen::Vector3d ones = Eigen::Vector3d::Ones();
  EXPECT_LT((sm.damping * ones).norm(), 1e-9 * sm.damping.norm());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
  const Eigen::MatrixXd minv = sm.mass.inverse();
  a.topRightCorner(3, 3).setIdentity();
  a.bottomLeftCorner(3, 3) = -minv * sm.stiffness;
  a.bottomRightCorner(3, 3) = -minv * sm.damping;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  int flexible = 0;
  for (int i = 0; i < ev.size(); ++i) {
    if (std::abs(ev(i)) < 1e-6) continue;  // rigid-body pair
    EXPECT_NEAR(-ev(i).real() / std::abs(ev(i)), 0.05, 1e-9);
    ++flexible;
  }
  EXPECT_EQ(flexible, 4);
}

}  // namespace
}  // namespace shakelab::plant

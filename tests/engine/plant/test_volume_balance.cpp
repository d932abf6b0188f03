// Volume balance of chamber 1 (Eq 4): the oil that entered through the valve, integral of
// Q1 dt, equals the change of oil stored in the chamber: compressibility,
// integral of (v0 + Aw x)/beta dP1, plus displacement, Aw (x_end - x_0). Both sides are
// evaluated by trapezoidal quadrature from the stepped states and chamber_flows(), not from
// the derivative, so the check is independent of how Eq 4 was coded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/plant/dynamics.hpp"
#include "engine/plant/plant_model.hpp"

namespace shakelab::plant {
namespace {

struct Balance {
  double inflow = 0, compress = 0, displace = 0, inflow_abs = 0;
  double p1_min = 1e300, p1_max = -1e300;
  double max_residual = 0, max_compress = 0;  // over every instant of the run
};

Balance run(const PlantParams& p, double seconds, double scale) {
  const PlantModel m = make_plant_model(p);
  PlantState s = rest_state(m);
  Balance b;
  const double x0 = s.x_m[0];
  const double h = m.dt_s;
  const long n = std::lround(seconds / h);
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    const double u = scale * (0.3 * std::sin(2 * std::numbers::pi * 7.0 * t) +
                              0.2 * std::sin(2 * std::numbers::pi * 29.0 * t + 1.0) +
                              0.1 * std::sin(2 * std::numbers::pi * 83.0 * t + 2.0));
    const PlantState before = s;
    const double q_before = chamber_flows(m, before).q1_m3_s;
    step(m, s, u);
    const double q_after = chamber_flows(m, s).q1_m3_s;
    b.inflow += 0.5 * h * (q_before + q_after);
    b.inflow_abs += 0.5 * h * (std::abs(q_before) + std::abs(q_after));
    const double v1_mid = m.v0_m3 + m.area_m2 * 0.5 * (before.x_m[0] + s.x_m[0]);
    b.compress += v1_mid / m.bulk_modulus_pa * (s.p1_pa - before.p1_pa);
    const double displace = m.area_m2 * (s.x_m[0] - x0);
    b.max_residual = std::max(b.max_residual, std::abs(b.inflow - b.compress - displace));
    b.max_compress = std::max(b.max_compress, std::abs(b.compress));
    b.p1_min = std::min(b.p1_min, s.p1_pa);
    b.p1_max = std::max(b.p1_max, s.p1_pa);
  }
  b.displace = m.area_m2 * (s.x_m[0] - x0);
  return b;
}

void expect_balanced(const Balance& b, double min_compress_share) {
  const double stored = b.compress + b.displace;
  std::printf(
      "inflow %.6e stored %.6e (compress %.3e, displace %.3e), |Q1| %.3e, P1 %.3g..%.3g, "
      "max residual %.3e, max compress %.3e\n",
      b.inflow, stored, b.compress, b.displace, b.inflow_abs, b.p1_min, b.p1_max, b.max_residual,
      b.max_compress);
  // Eq 4 holds while the chamber is full of oil: no cavitation clamp in these runs.
  ASSERT_GT(b.p1_min, 1e6);
  // Tolerance 1e-5 of the valve throughput (integral of |Q1|). Trapezoidal quadrature
  // errors largely cancel over oscillations; measured 5e-7 and 1e-6. A chamber equation
  // missing its displacement term, or with v0 in place of v0 + Aw x, fails by > 1e-4.
  // The balance must hold at every instant, not only at the end.
  EXPECT_NEAR(b.inflow, stored, 1e-5 * b.inflow_abs);
  EXPECT_LT(b.max_residual, 1e-5 * b.inflow_abs);
  // The test must exercise the term it is about: the stored-by-compression volume reaches
  // this share of the total valve throughput at some instant.
  EXPECT_GT(b.max_compress, min_compress_share * b.inflow_abs);
}

TEST(PlantVolumeBalance, ChamberOneTableOneLoad) {
  // Table 1 plant, 0.5 s: the valve's flow mostly displaces the piston; the residual mean
  // flow has to match the net displacement plus compression.
  const Balance b = run(PlantParams{}, 0.5, 1.0);
  expect_balanced(b, 0.02);  // measured 4 %
  EXPECT_GT(std::abs(b.displace), 1e-3 * b.inflow_abs);
}

TEST(PlantVolumeBalance, CompressibilityDominatedHeavyLoad) {
  // A 1000 t table barely moves: the inflow goes into compressing the oil.
  PlantParams p;
  p.structure.table_mass_kg = 1e6;
  p.structure.storeys = 0;
  const Balance b = run(p, 0.2, 0.05);
  expect_balanced(b, 0.2);  // measured 34 %
}

}  // namespace
}  // namespace shakelab::plant

// Sensor and valve noise of SimulatedPlant: configured rms per channel (within 5 %),
// reproducible from the seed, independent of how often read() is called, and exactly absent
// when switched off.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace shakelab::io {
namespace {

struct Rms {
  double x = 0, a = 0, spool = 0, p1 = 0, p2 = 0, ps = 0, pr = 0, valve = 0;
};

TEST(PlantNoise, EachChannelHasConfiguredRms) {
  plant::PlantParams p;
  SimulatedPlant plant(p, NoiseSettings{true, 42});
  const int n = 20000;  // rms estimate has relative sd 1/sqrt(2n) = 0.5 %: 5 % is 10 sd
  Rms s;
  for (int i = 0; i < n; ++i) {
    plant.write(0.0);
    plant.advance();
    const Measurements m = plant.read();
    const plant::PlantState& t = plant.true_state();
    auto sq = [](double e) { return e * e; };
    s.x += sq(m.x_m - t.x_m[0]);
    s.a += sq(m.a_m_s2 - plant.true_table_accel_m_s2());
    s.spool += sq(m.spool_m - t.spool_m);
    s.p1 += sq(m.p1_pa - t.p1_pa);
    s.p2 += sq(m.p2_pa - t.p2_pa);
    s.ps += sq(m.ps_pa - p.hydraulic.supply_pressure_pa);
    s.pr += sq(m.pr_pa - p.hydraulic.return_pressure_pa);
    s.valve += sq(plant.valve_input_v() - 0.0);
  }
  const double u = p.sensors.noise_rms_v;  // 2.8 mV
  auto check = [&](double sum, double gain, const char* name) {
    const double rms = std::sqrt(sum / n);
    EXPECT_NEAR(rms, u * gain, 0.05 * u * gain) << name;
  };
  check(s.x, 0.015, "x");
  check(s.a, 9.81, "a");
  check(s.spool, 1.8e-4, "spool");
  check(s.p1, 4e6, "P1");
  check(s.p2, 4e6, "P2");
  check(s.ps, 4e6, "PS");
  check(s.pr, 4e6, "PR");
  check(s.valve, 1.0, "valve input");
  // The valve noise really drives the plant: the spool moves.
  EXPECT_NE(plant.true_state().spool_m, 0.0);
}

std::vector<double> record(NoiseSettings noise, int n) {
  SimulatedPlant plant(plant::PlantParams{}, noise);
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    plant.write(0.01 * std::sin(0.01 * i));
    plant.advance();
    const Measurements m = plant.read();
    out.insert(out.end(),
               {m.x_m, m.a_m_s2, m.spool_m, m.p1_pa, m.p2_pa, m.ps_pa, m.pr_pa, m.load_cell_n});
  }
  return out;
}

TEST(PlantNoise, ReproducibleFromSeedAndDifferentAcrossSeeds) {
  const auto a = record({true, 7}, 2000);
  const auto b = record({true, 7}, 2000);
  const auto c = record({true, 8}, 2000);
  EXPECT_EQ(a, b);  // bit-for-bit
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += (a[i] == c[i]);
  EXPECT_LT(same, static_cast<int>(a.size() / 100));
}

TEST(PlantNoise, ResetAndSetNoiseRestartTheSequence) {
  SimulatedPlant plant(plant::PlantParams{}, {true, 3});
  std::vector<double> first;
  for (int i = 0; i < 100; ++i) {
    plant.advance();
    first.push_back(plant.read().a_m_s2);
  }
  plant.reset();
  for (int i = 0; i < 100; ++i) {
    plant.advance();
    EXPECT_EQ(plant.read().a_m_s2, first[i]) << i;
  }
  plant.set_noise({false, 3});
  EXPECT_EQ(plant.read().a_m_s2, plant.true_table_accel_m_s2());
}

TEST(PlantNoise, RepeatedReadsWithinACycleAgree) {
  SimulatedPlant plant(plant::PlantParams{}, {true, 11});
  for (int i = 0; i < 10; ++i) {
    plant.write(0.1);
    plant.advance();
    const Measurements m1 = plant.read();
    const Measurements m2 = plant.read();
    EXPECT_EQ(m1.x_m, m2.x_m);
    EXPECT_EQ(m1.a_m_s2, m2.a_m_s2);
    EXPECT_EQ(m1.p1_pa, m2.p1_pa);
    EXPECT_EQ(m1.load_cell_n, m2.load_cell_n);
  }
}

TEST(PlantNoise, OffMeansExactTrueValues) {
  plant::PlantParams p;
  SimulatedPlant plant(p, {false, 5});
  for (int i = 0; i < 500; ++i) {
    plant.write(0.2 * std::sin(0.05 * i));
    plant.advance();
    const Measurements m = plant.read();
    const plant::PlantState& t = plant.true_state();
    ASSERT_EQ(m.x_m, t.x_m[0]);
    ASSERT_EQ(m.spool_m, t.spool_m);
    ASSERT_EQ(m.p1_pa, t.p1_pa);
    ASSERT_EQ(m.p2_pa, t.p2_pa);
    ASSERT_EQ(m.ps_pa, p.hydraulic.supply_pressure_pa);
    ASSERT_EQ(m.pr_pa, p.hydraulic.return_pressure_pa);
    ASSERT_EQ(m.a_m_s2, plant.true_table_accel_m_s2());
    ASSERT_EQ(plant.valve_input_v(), m.valve_cmd_v);
  }
}

}  // namespace
}  // namespace shakelab::io

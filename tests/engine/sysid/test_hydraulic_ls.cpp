// Hydraulic least squares (Eq 23) on records of the simulated nonlinear plant. Truth is the
// plant's own parameters; Table 2's noise-free errors are <= 0.2 %, noisy ones <= 4.6 %.
#include "engine/sysid/hydraulic_ls.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "engine/io/simulated_plant.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::sysid {
namespace {

double rel(double got, double want) { return std::fabs(got - want) / std::fabs(want); }

IdentificationSettings short_settings(int blocks) {
  IdentificationSettings s;
  s.blocks = blocks;
  s.block_duration_s = 10.0;
  return s;
}

TEST(HydraulicLs, RecoversTheParametersFromANoiseFreeRecord) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p);
  const auto rec = record_identification(plant, short_settings(2));
  const auto h = identify_hydraulics(rec, p);
  const auto& t = p.hydraulic;
  EXPECT_LT(rel(h.area_m2, t.area_m2), 1e-4);
  EXPECT_LT(rel(h.rod_mass_kg, t.rod_mass_kg), 1e-4);
  EXPECT_LT(rel(h.rod_damping_ns_m, t.rod_damping_ns_m), 1e-3);
  EXPECT_LT(rel(h.bulk_modulus_pa, t.bulk_modulus_pa), 1e-3);
  // The linearisation of the orifice flows about Ps/2 is what limits g (paper: 0.092 %).
  EXPECT_LT(rel(h.flow_gain, t.flow_gain()), 3e-3);
  EXPECT_LT(rel(h.spool_gain_m_v, t.spool_gain_m_v), 1e-4);
  EXPECT_LT(rel(h.spool_time_constant_s, t.spool_time_constant_s), 1e-4);
  EXPECT_GT(h.condition_number, 1.0);
  EXPECT_LT(h.fit_residual_rel, 0.01);
  // Table 2's normalised flow gain.
  EXPECT_NEAR(normalised_flow_gain(t.flow_gain()), 3.5635e-6, 1e-9);
}

TEST(HydraulicLs, HeldCommandRegressorMattersForTheSpool) {
  // Regressing the half-step derivative on the *next* command (u_{n+1}, half a step too late)
  // instead of the held one biases tau and C_sp by about dt/(2 tau) = 0.5 %: the test shows
  // the discretisation choice is what gives the 1e-4 accuracy above.
  const plant::PlantParams p;
  io::SimulatedPlant plant(p);
  auto rec = record_identification(plant, short_settings(1));
  for (std::size_t i = 0; i + 1 < rec.size(); ++i) rec.u_v[i] = rec.u_v[i + 1];
  const auto h = identify_hydraulics(rec, p);
  EXPECT_GT(rel(h.spool_time_constant_s, p.hydraulic.spool_time_constant_s), 2e-3);
}

TEST(HydraulicLs, FilteredRegressionKeepsTheHeldCommandAligned) {
  // The filter that a noisy record needs must not move the held command against the spool: on
  // a noise-free record, filtered at 50 Hz, tau and C_sp stay within 0.1 %. Regressing on the
  // midpoint (u_i + u_i+1)/2 of the filtered command (half a step late) gave 0.74 % and 1.23 %
  // here, 1.68 % and 2.17 % with the shaped drive.
  const plant::PlantParams p;
  const auto& t = p.hydraulic;
  for (const auto kind : {ExcitationKind::kFlat, ExcitationKind::kShaped}) {
    io::SimulatedPlant plant(p);
    auto s = short_settings(2);
    s.excitation = kind;
    const auto rec = record_identification(plant, s);
    HydraulicLsOptions o;
    o.lowpass_hz = 50.0;
    const auto h = identify_hydraulics(rec, p, o);
    EXPECT_LT(rel(h.spool_gain_m_v, t.spool_gain_m_v), 1e-3) << static_cast<int>(kind);
    EXPECT_LT(rel(h.spool_time_constant_s, t.spool_time_constant_s), 1e-3)
        << static_cast<int>(kind);
  }
}

TEST(HydraulicLs, NoisyRecordGivesTable2LikeErrorsWithFilteringAndInstruments) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {true, 11});
  const auto rec = record_identification(plant, short_settings(4));
  HydraulicLsOptions o;
  o.lowpass_hz = 50.0;
  const auto h = identify_hydraulics(rec, p, o);
  const auto& t = p.hydraulic;
  EXPECT_LT(rel(h.area_m2, t.area_m2), 1e-3);
  EXPECT_LT(rel(h.bulk_modulus_pa, t.bulk_modulus_pa), 0.01);
  EXPECT_LT(rel(h.flow_gain, t.flow_gain()), 0.01);
  EXPECT_LT(rel(h.rod_damping_ns_m, t.rod_damping_ns_m), 0.01);
  EXPECT_LT(rel(h.spool_gain_m_v, t.spool_gain_m_v), 0.045);
  EXPECT_LT(rel(h.spool_time_constant_s, t.spool_time_constant_s), 0.05);
  // Plain least squares on the same noisy record is far off: the filter is not cosmetic.
  HydraulicLsOptions plain;
  plain.auto_lowpass_hz = 0.0;
  const auto raw = identify_hydraulics(rec, p, plain);
  EXPECT_GT(rel(raw.spool_time_constant_s, t.spool_time_constant_s), 0.2);
  EXPECT_GT(raw.fit_residual_rel, plain.auto_residual_threshold);
  // The default options notice the poor fit and filter by themselves.
  const auto autod = identify_hydraulics(rec, p);
  EXPECT_LT(rel(autod.spool_time_constant_s, t.spool_time_constant_s), 0.05);
  EXPECT_LT(rel(autod.bulk_modulus_pa, t.bulk_modulus_pa), 0.01);
}

TEST(HydraulicLs, RejectsAnInconsistentRecord) {
  IdentificationRecord rec;
  rec.allocate(2, 100, 1e-4);
  rec.blocks = 3;
  EXPECT_THROW((void)identify_hydraulics(rec, plant::PlantParams{}), std::invalid_argument);
  IdentificationRecord flat;
  flat.allocate(1, 1000, 1e-4);  // all zeros: nothing excited
  EXPECT_THROW((void)identify_hydraulics(flat, plant::PlantParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::sysid

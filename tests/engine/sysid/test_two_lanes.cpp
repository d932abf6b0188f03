// Post-processing on two lanes (sysid/two_lanes.hpp) against the serial code it replaces
// (SerialBlocks): the same record gives the same estimates, spectra, inverses and quality
// figures, bit for bit, noisy (filtered, instrumental variables, Hv) and noise-free.
#include "engine/sysid/two_lanes.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "engine/io/simulated_plant.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::sysid {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same(const FrequencyResponse& a, const FrequencyResponse& b, const char* what) {
  EXPECT_TRUE(same_bits(a.freq_hz, b.freq_hz)) << what;
  EXPECT_TRUE(same_bits(a.af, b.af)) << what;
  EXPECT_TRUE(same_bits(a.frf, b.frf)) << what;
  EXPECT_TRUE(same_bits(a.inv, b.inv)) << what;
  EXPECT_TRUE(same_bits(a.coherence, b.coherence)) << what;
}

void expect_same(const IdentificationResult& a, const IdentificationResult& b) {
  const HydraulicEstimate &h = a.hydraulics, &g = b.hydraulics;
  for (auto m : {&HydraulicEstimate::area_m2, &HydraulicEstimate::bulk_modulus_pa,
                 &HydraulicEstimate::flow_gain, &HydraulicEstimate::rod_damping_ns_m,
                 &HydraulicEstimate::rod_mass_kg, &HydraulicEstimate::spool_gain_m_v,
                 &HydraulicEstimate::spool_time_constant_s, &HydraulicEstimate::fit_residual_rel,
                 &HydraulicEstimate::condition_number}) {
    EXPECT_TRUE(same_bits(h.*m, g.*m)) << h.*m << " vs " << g.*m;
  }
  expect_same(a.response, b.response, "force response");
  expect_same(a.voltage_response, b.voltage_response, "voltage response");
  EXPECT_TRUE(same_bits(a.quality.hv_kappa, b.quality.hv_kappa));
  EXPECT_TRUE(same_bits(a.quality.mean_coherence_in_band, b.quality.mean_coherence_in_band));
  EXPECT_TRUE(same_bits(a.quality.excitation_rms_v, b.quality.excitation_rms_v));
  EXPECT_EQ(a.quality.estimator_reason, b.quality.estimator_reason);
}

TEST(TwoLanes, PostProcessingIsTheSerialCodesBitForBit) {
  const plant::PlantParams p;
  for (bool noisy : {true, false}) {
    IdentificationSettings s;
    s.blocks = 3;  // odd: the last block runs without a partner
    s.block_duration_s = 2.0;
    s.rest_duration_s = 0.5;
    if (noisy) s.estimator = Estimator::kHv;
    HydraulicLsOptions ls;
    ls.lowpass_hz = noisy ? 50.0 : 0.0;
    io::SimulatedPlant plant(p, {noisy, 5});
    const IdentificationRecord rec = record_identification(plant, s);
    const IdentificationResult two = identify_from_record(rec, s, p, ls);
    IdentificationResult one;
    {
      SerialBlocks serial;
      one = identify_from_record(rec, s, p, ls);
    }
    EXPECT_FALSE(SerialBlocks::active()) << "the guard restores the two lanes";
    SCOPED_TRACE(noisy ? "noisy" : "noise-free");
    expect_same(one, two);
  }
}

TEST(TwoLanes, RecordingIsTheSerialCodesBitForBit) {
  const plant::PlantParams p;
  IdentificationSettings s;
  s.blocks = 3;
  s.block_duration_s = 1.0;
  io::SimulatedPlant a(p, {true, 9}), b(p, {true, 9});
  const IdentificationRecord two = record_identification(a, s);
  IdentificationRecord one;
  {
    SerialBlocks serial;
    one = record_identification(b, s);
  }
  EXPECT_TRUE(same_bits(one.u_v, two.u_v));
  EXPECT_TRUE(same_bits(one.a_m_s2, two.a_m_s2));
  EXPECT_TRUE(same_bits(one.spool_m, two.spool_m));
}

}  // namespace
}  // namespace shakelab::sysid

// Identification with the electrical noise of Table 1 on every sensor and on the valve input:
// SNR-limited as specified (docs/model.md): poor coherence below 1 Hz, high in the mid band;
// the IF treatment shrinks the inverse where coherence is below the floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/linear_model.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::sysid {
namespace {

TEST(NoisyIdentification, HvIsCloseToTheModelInMidBandAndTheInverseIsShrunkWhereCoherenceIsPoor) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {true, 5});
  IdentificationSettings s;
  s.blocks = 4;
  s.block_duration_s = 10.0;
  s.estimator = Estimator::kHv;
  const auto res = identify(plant, s, p);  // hydraulic LS filters by itself (auto_lowpass_hz)
  const auto& r = res.response;
  std::vector<double> err;
  double coh_low = 0.0, coh_mid = 0.0;
  int n_low = 0, n_mid = 0, shrunk = 0;
  for (std::size_t k = 1; k < r.freq_hz.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f >= 10.0 && f <= 60.0) {
      const auto want = plant::accelerance(p, f);
      err.push_back(std::abs(r.af[k] - want) / std::abs(want));
      coh_mid += r.coherence[k];
      ++n_mid;
    }
    if (f >= 0.1 && f < 1.0) {
      coh_low += r.coherence[k];
      ++n_low;
    }
    if (f >= s.band_lo_hz && f <= s.band_hi_hz && r.coherence[k] < s.coherence_floor) {
      EXPECT_NEAR(std::abs(r.inv[k] * r.frf[k]), r.coherence[k] / s.coherence_floor, 1e-9) << f;
      ++shrunk;
    }
  }
  std::sort(err.begin(), err.end());
  // 4 blocks only (the paper uses 16): random error per bin ~ sqrt((1-g2)/(2 g2 n_blocks)).
  EXPECT_LT(err[err.size() / 2], 0.05);
  EXPECT_GT(coh_mid / n_mid, 0.9);
  EXPECT_LT(coh_low / n_low, 0.7);
  EXPECT_GT(shrunk, 0);
  EXPECT_EQ(shrunk, res.quality.low_coherence_bins);
  EXPECT_LT(res.quality.min_coherence_in_band, s.coherence_floor);
  // Hydraulics identified from the same noisy record are usable (Table 2 noisy: <= 4.6 %).
  EXPECT_LT(std::fabs(res.hydraulics.area_m2 / p.hydraulic.area_m2 - 1.0), 1e-3);
  EXPECT_LT(
      std::fabs(res.hydraulics.spool_time_constant_s / p.hydraulic.spool_time_constant_s - 1.0),
      0.05);
}

}  // namespace
}  // namespace shakelab::sysid

// Identification on the simulated nonlinear plant, noise-free, against the analytical
// responses of engine/plant/linear_model (the plant linearised at mid-stroke).
#include "engine/sysid/identification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/linear_model.hpp"

namespace shakelab::sysid {
namespace {

class NoiseFreeIdentification : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    settings_ = new IdentificationSettings;
    settings_->blocks = 2;
    settings_->block_duration_s = 10.0;  // df = 0.1 Hz
    io::SimulatedPlant plant(params_);
    result_ = new IdentificationResult(identify(plant, *settings_, params_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete settings_;
  }
  static inline plant::PlantParams params_{};
  static inline IdentificationSettings* settings_ = nullptr;
  static inline IdentificationResult* result_ = nullptr;
};

TEST_F(NoiseFreeIdentification, AccelerancesMatchTheAnalyticalModelIn2To80Hz) {
  const auto& r = result_->response;
  ASSERT_GT(r.freq_hz.size(), 1000u);
  EXPECT_NEAR(r.df_hz(), 0.1, 1e-12);
  int checked = 0;
  for (std::size_t k = 0; k < r.freq_hz.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f < 2.0 || f > 80.0) continue;
    const auto want = plant::accelerance(params_, f);
    // 0.5 %: the nonlinear plant at 20 mV is linear to ~1e-4; what remains is the sampled
    // (held-command) simulation against the continuous-time model.
    EXPECT_LT(std::abs(r.af[k] - want), 5e-3 * std::abs(want)) << f << " Hz";
    const auto frf = want / std::complex<double>(0.0, 2 * std::numbers::pi * f);
    EXPECT_LT(std::abs(r.frf[k] - frf), 5e-3 * std::abs(frf)) << f << " Hz";
    EXPECT_LT(std::abs(r.inv[k] * r.frf[k] - 1.0), 1e-12) << f << " Hz";  // plain inverse
    EXPECT_GT(r.coherence[k], 0.999) << f << " Hz";
    ++checked;
  }
  EXPECT_EQ(checked, 781);
}

TEST_F(NoiseFreeIdentification, InverseIsZeroOutsideTheBandAndQualityIsReported) {
  const auto& r = result_->response;
  for (std::size_t k = 0; k < r.freq_hz.size(); ++k) {
    if (k == 0 || r.freq_hz[k] < settings_->band_lo_hz || r.freq_hz[k] > settings_->band_hi_hz) {
      EXPECT_EQ(r.inv[k], std::complex<double>(0.0)) << r.freq_hz[k];
    }
  }
  EXPECT_NEAR(r.freq_hz.back(), 125.0, 0.1);  // stored up to 1.25 * band_hi
  const auto& q = result_->quality;
  EXPECT_GT(q.min_coherence_in_band, 0.99);
  EXPECT_GT(q.mean_coherence_in_band, q.min_coherence_in_band - 1e-15);
  EXPECT_EQ(q.low_coherence_bins, 0);
  EXPECT_EQ(q.band_hi_hz, 100.0);
  EXPECT_LT(std::fabs(result_->hydraulics.area_m2 - params_.hydraulic.area_m2), 1e-6);
}

TEST_F(NoiseFreeIdentification, VoltageResponseMatchesTheLinearModel) {
  const auto lin = plant::linearize_mid_stroke(params_);
  const auto& v = result_->voltage_response;
  for (double f : {2.0, 5.0, 10.0, 20.0, 40.0, 80.0}) {
    const auto k = static_cast<std::size_t>(std::llround(f / v.df_hz()));
    const auto want = plant::accel_over_voltage(lin, f);
    // Magnitude to 1 %; phase to the sampling delay: the accelerometer sample at t_n sees the
    // command held over the step before, i.e. about one step of lag (w*dt = 0.05 rad at 80 Hz).
    EXPECT_NEAR(std::abs(v.af[k]) / std::abs(want), 1.0, 0.01) << f;
    const double lag = 2 * std::numbers::pi * f * params_.dt_s;
    EXPECT_NEAR(std::arg(v.af[k] / want), 0.0, 1.2 * lag + 1e-3) << f;
    EXPECT_LT(std::abs(v.inv[k] * v.af[k] - 1.0), 1e-12) << f;
  }
}

TEST(RegularisedInverse, ShrinksLowCoherenceBinsAndZeroesOutsideTheBand) {
  const std::vector<double> f = {0.0, 1.0, 2.0, 3.0, 4.0};
  const std::vector<std::complex<double>> h = {1.0, {0.0, 2.0}, 4.0, 0.5, 1.0};
  const std::vector<double> c = {1.0, 1.0, 0.25, 0.6, 1.0};
  const auto inv = regularised_inverse(f, h, c, 0.5, 3.5, 0.5);
  EXPECT_EQ(inv[0], std::complex<double>(0.0));                          // DC
  EXPECT_LT(std::abs(inv[1] - std::complex<double>(0.0, -0.5)), 1e-15);  // plain inverse
  EXPECT_NEAR(inv[2].real(), 0.25 * (0.25 / 0.5), 1e-15);                // shrunk by g2/floor
  EXPECT_NEAR(inv[3].real(), 2.0, 1e-15);                                // above the floor
  EXPECT_EQ(inv[4], std::complex<double>(0.0));                          // outside the band
}

TEST(Interpolate, IsLinearOnTheGridAndZeroOutside) {
  const std::vector<double> f = {0.0, 0.5, 1.0};
  const std::vector<std::complex<double>> h = {0.0, {1.0, 1.0}, 3.0};
  EXPECT_LT(std::abs(interpolate(f, h, 0.75) - std::complex<double>(2.0, 0.5)), 1e-15);
  EXPECT_LT(std::abs(interpolate(f, h, 1.0) - 3.0), 1e-15);
  EXPECT_EQ(interpolate(f, h, 1.2), std::complex<double>(0.0));
  EXPECT_EQ(interpolate(f, h, -0.1), std::complex<double>(0.0));
}

TEST(Identification, RecordThatDoesNotMatchTheSettingsIsRejected) {
  IdentificationRecord rec;
  rec.allocate(1, 1000, 1e-4);
  IdentificationSettings s;  // 16 x 20 s
  EXPECT_THROW((void)identify_from_record(rec, s, plant::PlantParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::sysid

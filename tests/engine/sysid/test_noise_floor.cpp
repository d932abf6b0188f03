// Issue 19: the noise floor recorded at rest before an identification, the estimator `auto`
// chooses from it, and the figures the identification reports per band.
#include "engine/sysid/noise_floor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "engine/io/gaussian_rng.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/sysid/excitation.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::sysid {
namespace {

// A rest record of white gaussian noise of known rms on every channel, plus a slow creep of
// the displacement and constant pressures (what a table at rest shows).
IdentificationRecord::Rest white_rest(std::size_t n, double sa, double sp, double sx) {
  io::GaussianRng rng(42);
  IdentificationRecord::Rest r;
  for (std::size_t i = 0; i < n; ++i) {
    r.a_m_s2.push_back(sa * rng.normal());
    r.p1_pa.push_back(14e6 + sp * rng.normal());
    r.p2_pa.push_back(14e6 + sp * rng.normal());
    r.x_m.push_back(1e-3 + 1e-6 * static_cast<double>(i) + sx * rng.normal());
    r.spool_m.push_back(0.0);
  }
  return r;
}

TEST(NoiseFloor, RmsPerChannelAboutTheTrend) {
  const double sa = 0.027, sp = 11.2e3, sx = 4.2e-5, aw = 5.9e-3;
  const auto rest = white_rest(20000, sa, sp, sx);
  const auto nf = measure_noise_floor(rest, 1e-4, aw);
  ASSERT_TRUE(nf.measured);
  EXPECT_DOUBLE_EQ(nf.duration_s, 2.0);
  // 20000 samples: the rms of white noise is known to about 1/sqrt(2 n) = 0.5 %.
  EXPECT_NEAR(nf.accel_rms_m_s2 / sa, 1.0, 0.025);
  EXPECT_NEAR(nf.p1_rms_pa / sp, 1.0, 0.025);
  EXPECT_NEAR(nf.p2_rms_pa / sp, 1.0, 0.025);
  EXPECT_NEAR(nf.force_rms_n / (aw * std::sqrt(2.0) * sp), 1.0, 0.025);
  // The creep (1e-6 m per sample: 20 mm over the record) is not noise.
  EXPECT_NEAR(nf.displacement_rms_m / sx, 1.0, 0.025);
  EXPECT_EQ(nf.spool_rms_m, 0.0);
  EXPECT_FALSE(measure_noise_floor({}, 1e-4, aw).measured);
}

TEST(NoiseFloor, RestSpectraOfWhiteNoiseMatchTheDeclaredChain) {
  // The sensor chain's white noise, measured by Welch on a rest record, equals what the chain
  // declares in the SpectralAccumulator's units (N sigma^2 per bin), on average over the band.
  plant::SensorParams sc;
  const double aw = 5.9e-3, dt = 1e-4;
  const std::size_t block = 40000, bins = 5000;
  const auto rest = white_rest(20000, sc.accel_gain_m_s2_v * sc.noise_rms_v,
                               sc.pressure_gain_pa_v * sc.noise_rms_v, 0.0);
  const auto measured = rest_noise_spectra(rest, dt, aw, block, bins);
  const auto declared = declared_noise_spectra(sc, aw, block, bins);
  ASSERT_TRUE(measured.measured);
  ASSERT_FALSE(declared.measured);
  double mf = 0, ma = 0;
  for (std::size_t k = 1; k < bins; ++k) {
    mf += measured.force[k] / declared.force[k];
    ma += measured.accel[k] / declared.accel[k];
  }
  // 7 half-overlapping segments x ~200 Welch bins averaged: a few percent.
  EXPECT_NEAR(mf / (bins - 1), 1.0, 0.05);
  EXPECT_NEAR(ma / (bins - 1), 1.0, 0.05);
  EXPECT_THROW((void)rest_noise_spectra(white_rest(10, 1, 1, 1), dt, aw, block, bins),
               std::invalid_argument);
}

TEST(NoiseFloor, SensorRatioIgnoresRealMotionBelowItsBand) {
  // White sensor noise plus motion the force really makes (a 30 Hz line on both channels,
  // related by a 1/1500 kg mass, far above the noise in band): the ratio read above 500 Hz is
  // the sensors' own, the in-band one is not.
  const double aw = 5.9e-3, dt = 1e-4, sa = 0.0275, sp = 11.2e3;
  auto rest = white_rest(20000, sa, sp, 0.0);
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const double f = 2000.0 * std::sin(2.0 * std::numbers::pi * 30.0 * static_cast<double>(i) * dt);
    rest.p1_pa[i] += 0.5 * f / aw;
    rest.p2_pa[i] -= 0.5 * f / aw;
    rest.a_m_s2[i] += f / 1500.0;
  }
  const double white = sa * sa / (2.0 * aw * aw * sp * sp);
  const auto n = rest_noise_spectra(rest, dt, aw, 40000, 5000, 500.0);
  EXPECT_NEAR(n.sensor_ratio / white, 1.0, 0.05);
  double in_a = 0, in_f = 0;
  for (std::size_t k = 1; k < 4000; ++k) {
    in_a += n.accel[k];
    in_f += n.force[k];
  }
  EXPECT_GT(std::abs(in_a / in_f / white - 1.0), 0.3);  // what the in-band ratio would give
  EXPECT_EQ(rest_noise_spectra(rest, dt, aw, 40000, 5000).sensor_ratio, 0.0);  // not asked
}

IdentificationSettings short_settings() {
  IdentificationSettings s;
  s.blocks = 4;
  s.block_duration_s = 5.0;
  s.band_lo_hz = 0.5;
  s.estimator = Estimator::kAuto;
  return s;
}

TEST(NoiseFloor, AutoChoosesHvWithNoiseAndSaysWhy) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {true, 3});
  const auto res = identify(plant, short_settings(), p);
  const auto& q = res.quality;
  EXPECT_EQ(q.estimator_used, Estimator::kHv);
  EXPECT_NE(q.estimator_reason.find("auto chose Hv"), std::string::npos) << q.estimator_reason;
  EXPECT_NE(q.estimator_reason.find("noise floor measured at rest"), std::string::npos);
  // The sensor-noise parts of the floor (Table 1: 2.8 mV x gain) are what the rest record
  // shows where nothing else moves: displacement 42 um, spool 0.50 um (the valve noise moves
  // the spool by 0.035 um rms only, in quadrature). The acceleration and pressures also carry
  // the oil column's real response to the valve noise, so they read at least the sensor noise.
  ASSERT_TRUE(q.noise_floor.measured);
  const auto& s = p.sensors;
  EXPECT_NEAR(q.noise_floor.displacement_rms_m / (s.displacement_gain_m_v * s.noise_rms_v), 1.0,
              0.05);
  EXPECT_NEAR(q.noise_floor.spool_rms_m / (s.spool_gain_m_v * s.noise_rms_v), 1.0, 0.05);
  EXPECT_GT(q.noise_floor.accel_rms_m_s2, 0.95 * s.accel_gain_m_s2_v * s.noise_rms_v);
  EXPECT_GT(q.noise_floor.p1_rms_pa, 0.95 * s.pressure_gain_pa_v * s.noise_rms_v);
  // Hv's noise ratio is measured above 500 Hz, where the table's real motion under the valve
  // noise has died out: the sensors' own ratio (8.64e-8) to the 2 s record's statistics (about
  // 1000 Welch bins x 7 segments: ~1 %). In band the same record reads 30 % high (1.13e-7 on
  // seed 1), which biased Hv at 40-80 Hz.
  const double chain = (s.accel_gain_m_s2_v * s.accel_gain_m_s2_v) /
                       (2.0 * p.hydraulic.area_m2 * p.hydraulic.area_m2 * s.pressure_gain_pa_v *
                        s.pressure_gain_pa_v);
  EXPECT_NEAR(q.hv_kappa / chain, 1.0, 0.06) << q.estimator_reason;
  EXPECT_NE(q.estimator_reason.find("above 5 x band_hi_hz"), std::string::npos);
  // Bands cover the identification band; SNR falls towards low frequency, as the coherence.
  ASSERT_GE(q.bands.size(), 4u);
  EXPECT_EQ(q.bands.front().lo_hz, 0.5);
  EXPECT_EQ(q.bands.back().hi_hz, 100.0);
  EXPECT_LT(q.bands.front().force_snr_db, q.bands[2].force_snr_db);
  EXPECT_LT(q.bands.front().mean_coherence, q.bands[2].mean_coherence);
  EXPECT_GT(q.bands.front().h1_bias, 0.01);  // what made auto choose Hv
  for (const auto& b : q.bands) EXPECT_GT(b.excitation_rms_v, 0.0);
  EXPECT_NEAR(q.excitation_peak_v, 0.02, 1e-12);
}

TEST(NoiseFloor, AutoChoosesH1WithoutNoise) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p);
  const auto res = identify(plant, short_settings(), p);
  const auto& q = res.quality;
  EXPECT_EQ(q.estimator_used, Estimator::kH1);
  EXPECT_NE(q.estimator_reason.find("auto chose H1"), std::string::npos) << q.estimator_reason;
  EXPECT_EQ(q.noise_floor.accel_rms_m_s2, 0.0);
  for (const auto& b : q.bands) {
    EXPECT_EQ(b.h1_bias, 0.0);
    EXPECT_EQ(b.force_snr_db, 200.0);  // "no measurable noise"
  }
  // Without a rest record auto reads the declared chain (2.8 mV): Hv, and it says so.
  auto s = short_settings();
  s.rest_duration_s = 0.0;
  const auto res0 = identify(plant, s, p);
  EXPECT_FALSE(res0.quality.noise_floor.measured);
  EXPECT_EQ(res0.quality.estimator_used, Estimator::kHv);
  EXPECT_NE(res0.quality.estimator_reason.find("sensor chain declares"), std::string::npos);
}

TEST(NoiseFloor, ExplicitEstimatorIsKept) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {true, 3});
  auto s = short_settings();
  s.estimator = Estimator::kH1;
  const auto res = identify(plant, s, p);
  EXPECT_EQ(res.quality.estimator_used, Estimator::kH1);
  EXPECT_EQ(res.quality.estimator_reason, "H1, as requested");
  EXPECT_EQ(res.quality.hv_kappa, 0.0);
}

}  // namespace
}  // namespace shakelab::sysid

// The engine's one reference builder: the integration-band policy, records and drives at the
// control period, and the played figures against analytical values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/jobs/reference.hpp"

namespace shakelab::jobs {
namespace {
constexpr double kDt = 1e-4;

TEST(Reference, IntegrationBandIsAnOctaveBelowAndAQuarterAboveCappedBelowNyquist) {
  const auto b = integration_band(1.0, 80.0, kDt);  // Section 4's reference
  EXPECT_EQ(b.lo_hz, 0.5);
  EXPECT_EQ(b.hi_hz, 100.0);
  EXPECT_EQ(integration_band(10.0, 4000.0, kDt).hi_hz, 4500.0);  // 0.9 x 5 kHz
}

TEST(Reference, RandomAndSweepTakeThePolicyRecordsTheirOwnNyquist) {
  signal::RandomReferenceSpec r;
  r.band_lo_hz = 2.0;
  r.band_hi_hz = 40.0;
  r.duration_s = 1.0;
  r.dt_s = 0.123;  // ignored: the control period is used
  const auto random = build_reference(r, kDt);
  EXPECT_EQ(random.a_m_s2.size(), 10000u);
  EXPECT_EQ(random.band.lo_hz, 1.0);
  EXPECT_EQ(random.band.hi_hz, 50.0);

  const auto sweep = build_reference(SweepReference{60.0, 3.0, 1.0, 2.0}, kDt);  // a down-sweep
  EXPECT_EQ(sweep.band.lo_hz, 1.5);
  EXPECT_EQ(sweep.band.hi_hz, 75.0);

  const auto rec = build_reference(RecordReference{0.005, std::vector<double>(200, 0.0), 2.0}, kDt);
  EXPECT_EQ(rec.band.lo_hz, 0.1);
  EXPECT_EQ(rec.band.hi_hz, 100.0);  // the record's own Nyquist frequency
}

TEST(Reference, ARecordIsScaledAndResampledAndADriveAtTheControlPeriodIsKept) {
  std::vector<double> a(101);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = 0.01 * static_cast<double>(i);  // a ramp
  const auto rec = build_reference(RecordReference{1e-3, a, 3.0}, kDt);
  ASSERT_EQ(rec.a_m_s2.size(), 1001u);
  EXPECT_NEAR(rec.a_m_s2[500], 3.0 * 0.5, 1e-9);  // midway, exactly on the ramp
  const std::vector<double> drive{0.1, -0.2, 0.3};
  EXPECT_EQ(drive_at(drive, kDt, kDt), drive);
  EXPECT_EQ(drive_at(std::vector<double>(11, 1.0), 1e-3, kDt).size(), 101u);
}

TEST(Reference, PlayedFiguresOfASineMatchItsIntegrals) {
  // 1 m/s^2 at 5 Hz under a Hann envelope over 8 s (it starts and ends at rest, so its
  // integrals are the sine's, up to the slowly varying envelope): velocity 1/w, displacement
  // 1/w^2 at the centre; rms 1/sqrt(2) x sqrt(3/8) (the Hann window's power).
  const double f = 5.0, w = 2 * std::numbers::pi * f, T = 8.0;
  std::vector<double> a(80000);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double t = static_cast<double>(i) * kDt, e = std::sin(std::numbers::pi * t / T);
    a[i] = e * e * std::sin(w * t);
  }
  BuiltReference ref{a, integration_band(f, f, kDt)};
  const auto st = played_reference_stats(ref, 2.0, kDt);  // +6 dB
  EXPECT_NEAR(st.peak_accel_m_s2, 2.0, 1e-3);
  EXPECT_NEAR(st.rms_accel_m_s2, 2.0 * std::sqrt(0.5 * 3.0 / 8.0), 1e-3);
  EXPECT_NEAR(st.peak_velocity_m_s, 2.0 / w, 0.01 * 2.0 / w);
  EXPECT_NEAR(st.peak_displacement_m, 2.0 / (w * w), 0.01 * 2.0 / (w * w));
  // Too short to integrate: the peaks of a only.
  const auto tiny = played_reference_stats(BuiltReference{{1.0, -3.0}, {}}, 1.0, kDt);
  EXPECT_EQ(tiny.peak_accel_m_s2, 3.0);
  EXPECT_EQ(tiny.peak_displacement_m, 0.0);
}

}  // namespace
}  // namespace shakelab::jobs

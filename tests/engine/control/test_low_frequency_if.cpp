// The low-frequency impedance model: fitted exactly to a response that follows it where the
// coherence is good, whatever the identification says where it is poor; it replaces the IF
// below the blend band and leaves it untouched above.
#include "engine/control/low_frequency_if.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace shakelab::control {
namespace {

TEST(LowFrequencyIf, FitsMassCurvatureAndDampingAndReplacesThePoorLines) {
  const LowFrequencyModel truth{1000.0, 5080.0, 0.8};
  sysid::FrequencyResponse r;
  for (double f = 0.1; f <= 20.0 + 1e-9; f += 0.05) {
    const bool poor = f < 0.5;
    // Below 0.5 Hz: what a noisy identification gives (a shrunk, wrong inverse, low coherence).
    const std::complex<double> z =
        poor ? 0.1 * truth.impedance(f) * std::polar(1.0, 0.7) : truth.impedance(f);
    r.freq_hz.push_back(f);
    r.inv.push_back(z);
    r.frf.push_back(1.0 / z);
    r.af.push_back(0.0);
    r.coherence.push_back(poor ? 0.05 : 0.99);
  }
  const LowFrequencyModel m = fit_low_frequency(r);
  EXPECT_NEAR(m.mass_kg, truth.mass_kg, 1e-6 * truth.mass_kg);
  EXPECT_NEAR(m.mass_w2_kg_s2, truth.mass_w2_kg_s2, 1e-6);
  EXPECT_NEAR(m.damping_ns_m, truth.damping_ns_m, 1e-6 * truth.damping_ns_m);
  const auto e = extend_low_frequency(r);
  for (std::size_t k = 0; k < r.freq_hz.size(); ++k) {
    const double f = r.freq_hz[k];
    if (f <= 3.0) {
      EXPECT_NEAR(std::abs(e.inv[k] - truth.impedance(f)), 0.0, 1e-9 * std::abs(truth.impedance(f)))
          << f;
      EXPECT_NEAR(std::abs(e.frf[k] * e.inv[k] - 1.0), 0.0, 1e-12);
    } else {
      EXPECT_EQ(e.inv[k], r.inv[k]) << f;
    }
  }
  LowFrequencyOptions bad;
  bad.fit_lo_hz = 50.0;
  bad.fit_hi_hz = 60.0;
  EXPECT_THROW((void)fit_low_frequency(r, bad), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::control

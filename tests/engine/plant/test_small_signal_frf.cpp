// Small-signal sine responses of the nonlinear simulator match the analytical linear FRFs:
// voltage -> table acceleration (whole model) and pressure force -> acceleration (AF).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "engine/plant/linear_model.hpp"
#include "plant_test_support.hpp"

namespace shakelab::plant {
namespace {

using testing::sine_response;

double phase_deg(std::complex<double> z) { return std::arg(z) * 180.0 / testing::kPi; }

double phase_diff_deg(std::complex<double> a, std::complex<double> b) { return phase_deg(a / b); }

TEST(PlantSmallSignal, SineResponsesMatchLinearFrf) {
  const PlantParams p;
  const LinearModel lin = linearize_mid_stroke(p);
  // 5 mV: pressure swings stay below ~0.2 MPa of the 14 MPa operating drop, so the sqrt flow
  // law is linear to ~1e-4. Fade in over 0.5 s, settle to 2.5 s (the slowest pole, 6.1 Hz,
  // decays as exp(-1.46 t)), record 2 s = whole periods of every test frequency.
  for (double f : {1.0, 3.0, 12.0, 25.0, 50.0, 100.0}) {
    const auto r = sine_response(p, f, 5e-3, 0.5, 2.5, 2.0);
    const std::complex<double> g_sim = r.a / r.u;
    const std::complex<double> g_lin = accel_over_voltage(lin, f);
    const std::complex<double> af_sim = r.a / r.f_press;
    const std::complex<double> af_lin = accelerance(p, f);
    std::printf("f %6.1f  |a/u| sim %.5g lin %.5g (%.3f %%, %.3f deg)  |AF| %.3f %%, %.3f deg\n", f,
                std::abs(g_sim), std::abs(g_lin), 100.0 * (std::abs(g_sim) / std::abs(g_lin) - 1.0),
                phase_diff_deg(g_sim, g_lin), 100.0 * (std::abs(af_sim) / std::abs(af_lin) - 1.0),
                phase_diff_deg(af_sim, af_lin));
    // Tolerance: 0.2 % in magnitude and 0.2 degree in phase (residual start-up transients
    // and the flow nonlinearity; measured <= 0.02 % and 0.05 deg). The held input's half-step
    // delay (1.8 deg at 100 Hz) is accounted for by the zero-order-hold factor, not hidden
    // in the tolerance.
    EXPECT_NEAR(std::abs(g_sim) / std::abs(g_lin), 1.0, 0.002) << f << " Hz";
    EXPECT_NEAR(phase_diff_deg(g_sim, g_lin), 0.0, 0.2) << f << " Hz";
    EXPECT_NEAR(std::abs(af_sim) / std::abs(af_lin), 1.0, 0.002) << f << " Hz";
    EXPECT_NEAR(phase_diff_deg(af_sim, af_lin), 0.0, 0.2) << f << " Hz";
  }
}

}  // namespace
}  // namespace shakelab::plant

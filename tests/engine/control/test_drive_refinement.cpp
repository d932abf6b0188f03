// Pre-run drive refinement against a closed loop simulated exactly in the frequency domain:
// a rigid mass M driven by the FL drive D and by the TVC, a = (FRF D + L a_ref) / (1 + L)
// with FRF = 1/(j w M) and L the loop model's own gain. When the model matches the plant, one
// step of relaxation k leaves (1 - k) of the error, whatever the level of the pre-run.
#include "engine/control/drive_refinement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/control/drive.hpp"
#include "engine/signal/fft.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMass = 5080.0;

sysid::FrequencyResponse mass_response(double df, double f_max) {
  sysid::FrequencyResponse r;
  for (double f = df; f <= f_max + 1e-9; f += df) {
    const std::complex<double> s(0.0, 2 * kPi * f);
    r.freq_hz.push_back(f);
    r.inv.push_back(s * kMass);
    r.frf.push_back(1.0 / (s * kMass));
    r.af.push_back(1.0 / kMass);
    r.coherence.push_back(1.0);
  }
  return r;
}

// The closed loop, linear convolution: a = IFFT[(FRF D + L A_ref) / (1 + L)].
std::vector<double> closed_loop(const std::vector<double>& drive, const std::vector<double>& aref,
                                double dt, const sysid::FrequencyResponse& r, const LoopModel& m) {
  const std::size_t n = drive.size(), nfft = signal::next_fast_size(2 * n);
  const double df = 1.0 / (nfft * dt);
  signal::RealFft fft(nfft);
  std::vector<double> bd(nfft, 0.0), ba(nfft, 0.0);
  std::copy(drive.begin(), drive.end(), bd.begin());
  std::copy(aref.begin(), aref.end(), ba.begin());
  auto D = fft.forward(bd), A = fft.forward(ba);
  const auto frf = interpolate_response(r.freq_hz, r.frf, fft.bins(), df);
  const auto l = interpolate_response(r.freq_hz, tvc_loop_gain(r, m), fft.bins(), df);
  std::vector<std::complex<double>> out(fft.bins(), 0.0);
  for (std::size_t k = 1; k < out.size(); ++k)
    out[k] = (frf[k] * D[k] + l[k] * A[k]) / (1.0 + l[k]);
  auto a = fft.inverse(out);
  a.resize(n);
  return a;
}

struct Case {
  double dt = 1e-3;
  std::vector<double> aref;
  sysid::FrequencyResponse r = mass_response(0.05, 200.0);
  LoopModel loop;
  Case() {
    const std::size_t n = 40000;
    aref.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = i * dt, w = std::pow(std::sin(kPi * t / (n * dt)), 2);
      aref[i] = w * (2.0 * std::sin(2 * kPi * 0.7 * t) + std::sin(2 * kPi * 4.3 * t));
    }
    loop.dt_s = dt;
    loop.gains = {1.0, 0.5, 0.25};
  }
};

TEST(DriveRefinement, ClosedLoopInversionRemovesTheErrorInOneStep) {
  Case c;
  // A drive 40 % short and a little delayed: what a poor low-frequency IF gives.
  auto d0 = fl_drive(c.aref, c.dt, c.r, DriveConvolution::kLinear);
  for (double& v : d0) v *= 0.6;
  for (double level : {0.25, 1.0}) {
    std::vector<double> played = c.aref;
    for (double& v : played) v *= level;
    std::vector<double> dl = d0;
    for (double& v : dl) v *= level;
    const auto a0 = closed_loop(dl, played, c.dt, c.r, c.loop);
    const double e0 = signal::rms_difference(played, a0) / level;
    ASSERT_GT(e0, 1e-6);
    for (double k : {1.0, 0.5}) {
      RefinementOptions o;
      o.relaxation = k;
      o.band_lo_hz = 0.05;
      o.band_hi_hz = 100.0;
      o.min_coherence = 0.0;
      o.coherence_segment_s = 8.0;  // long against the closed loop's memory (bias, Bendat)
      RefinementReport rep;
      const auto d1 = refine_drive(d0, played, a0, level, c.dt, c.r, c.loop, o, &rep);
      EXPECT_NEAR(rep.error_rms_m_s2, e0, 1e-12 * e0);
      const auto a1 = closed_loop(d1, c.aref, c.dt, c.r, c.loop);
      const double e1 = signal::rms_difference(c.aref, a1);
      // What is left: (1 - k) of the error, plus the share the coherence weighting withheld
      // (the Welch coherence of clean signals is 1 to ~1e-6 on lines with power).
      EXPECT_NEAR(e1 / e0, 1.0 - k, 0.02) << "level " << level << " k " << k;
    }
  }
}

TEST(DriveRefinement, WithoutTheClosedLoopFactorTheUpdateStalls) {
  // The same step with the TVC's (1 + L) left out (a loop model with no gains) corrects a
  // small fraction: at 0.7 Hz |1 + L| is several hundred.
  Case c;
  auto d0 = fl_drive(c.aref, c.dt, c.r, DriveConvolution::kLinear);
  for (double& v : d0) v *= 0.6;
  const auto a0 = closed_loop(d0, c.aref, c.dt, c.r, c.loop);
  RefinementOptions o;
  o.relaxation = 1.0;
  o.band_lo_hz = 0.05;
  o.min_coherence = 0.0;
  LoopModel open = c.loop;
  open.gains = {0.0, 0.0, 0.0};
  const auto d1 = refine_drive(d0, c.aref, a0, 1.0, c.dt, c.r, open, o);
  const auto a1 = closed_loop(d1, c.aref, c.dt, c.r, c.loop);
  EXPECT_GT(signal::rms_difference(c.aref, a1) / signal::rms_difference(c.aref, a0), 0.9);
}

TEST(DriveRefinement, CoherenceOfIdenticalAndIndependentSignals) {
  std::vector<double> x(20000), y(20000);
  std::uint64_t s = 1;
  auto u = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5;
  };
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = u(), y[i] = u();
  const auto same = coherence_on_grid(x, x, 1000, 4000);
  const auto indep = coherence_on_grid(x, y, 1000, 4000);
  double m = 0;
  for (std::size_t k = 4; k + 4 < same.size(); ++k) {
    EXPECT_NEAR(same[k], 1.0, 1e-9);
    m += indep[k];
  }
  // 39 segments: the bias of an independent pair's coherence is about 1/39.
  EXPECT_LT(m / static_cast<double>(same.size() - 8), 0.06);
}

TEST(DriveRefinement, RefusesBadInputs) {
  Case c;
  const std::vector<double> d(c.aref.size(), 0.0);
  RefinementOptions o;
  EXPECT_THROW((void)refine_drive(d, c.aref, std::vector<double>(10), 1.0, c.dt, c.r, c.loop, o),
               std::invalid_argument);
  EXPECT_THROW((void)refine_drive(d, c.aref, c.aref, 0.0, c.dt, c.r, c.loop, o),
               std::invalid_argument);
  o.relaxation = 1.5;
  EXPECT_THROW((void)refine_drive(d, c.aref, c.aref, 1.0, c.dt, c.r, c.loop, o),
               std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::control

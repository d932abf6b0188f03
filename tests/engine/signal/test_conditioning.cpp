#include "engine/signal/conditioning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/signal/reference.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::signal {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> sines(double dt, double T,
                          std::initializer_list<std::pair<double, double>> fa) {
  const auto n = static_cast<std::size_t>(std::llround(T / dt)) + 1;
  std::vector<double> a(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    for (auto [f, amp] : fa) a[i] += amp * std::sin(2 * kPi * f * t);
  }
  return a;
}

TEST(Conditioning, IntegralFromRestIsExactForPiecewiseLinearAcceleration) {
  const double dt = 0.01, k = 0.7;
  std::vector<double> a(501);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = k * static_cast<double>(i) * dt;
  const auto m = integrate_from_rest(a, dt);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double t = static_cast<double>(i) * dt;
    EXPECT_NEAR(m.velocity[i], k * t * t / 2, 1e-12);
    EXPECT_NEAR(m.displacement[i], k * t * t * t / 6, 1e-12);
  }
}

// A pure polynomial drift of the acceleration is removed exactly by the baseline of its order;
// added to an oscillation that rests at both ends, the 2 m displacement drift goes and the
// oscillation stays (its own projection on t^2, t^3 is what remains: a few % of its peak).
TEST(Conditioning, BaselineRemovesPolynomialDrift) {
  const double dt = 1e-3, T = 20.0;
  const auto n = static_cast<std::size_t>(T / dt) + 1;
  std::vector<double> drift(n), quad(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    drift[i] = 0.01 + 0.002 * t;
    quad[i] = drift[i] - 3e-5 * t * t;
  }
  EXPECT_LT(peak_abs(remove_baseline(drift, dt, Baseline::kLinear)), 1e-9);
  EXPECT_LT(peak_abs(remove_baseline(quad, dt, Baseline::kQuadratic)), 1e-9);
  EXPECT_GT(peak_abs(remove_baseline(quad, dt, Baseline::kLinear)), 1e-4);  // order matters

  // d(t) = 0.01 sin^2(pi t / T) sin(2 pi t): rests at both ends.
  std::vector<double> clean(n), dirty(n);
  std::vector<double> d_clean(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt, p = kPi / T, w = 2 * kPi;
    const double s = std::sin(p * t), c = std::cos(p * t);
    const double e = s * s, e1 = 2 * s * c * p, e2 = 2 * (c * c - s * s) * p * p;
    d_clean[i] = 0.01 * e * std::sin(w * t);
    clean[i] =
        0.01 * (e2 * std::sin(w * t) + 2 * e1 * w * std::cos(w * t) - e * w * w * std::sin(w * t));
    dirty[i] = clean[i] + drift[i];
  }
  const auto fixed = integrate_from_rest(remove_baseline(dirty, dt, Baseline::kLinear), dt);
  EXPECT_GT(std::fabs(integrate_from_rest(dirty, dt).displacement.back()), 2.0);
  EXPECT_LT(rms_difference(fixed.displacement, d_clean), 0.05 * peak_abs(d_clean));
}

// |H|^2 of an order-4 Butterworth: 1/2 at the corner, (f/fc)^8 far below, 1 far above, and no
// phase shift anywhere (checked away from the record's ends).
TEST(Conditioning, ZeroPhaseHighPassHasButterworthSquaredGainAndNoDelay) {
  const double dt = 1e-3, T = 60.0, fc = 0.5;
  for (auto [f, gain] :
       {std::pair{0.5, 0.5}, std::pair{2.0, 65536.0 / 65537.0}, std::pair{0.125, 1.0 / 65537.0}}) {
    const auto a = sines(dt, T, {{f, 1.0}});
    const auto h = highpass_zero_phase(a, dt, fc, 4).accel;
    ASSERT_EQ(h.size(), a.size());
    double worst = 0.0;
    for (std::size_t i = a.size() / 4; i < 3 * a.size() / 4; ++i)
      worst = std::max(worst, std::fabs(h[i] - gain * a[i]));
    EXPECT_LT(worst, 2e-3) << f << " Hz";
  }
  EXPECT_THROW((void)highpass_zero_phase(std::vector<double>(10, 0.0), dt, 0.0),
               std::invalid_argument);
  EXPECT_THROW((void)highpass_zero_phase(std::vector<double>(10, 0.0), dt, 600.0),
               std::invalid_argument);
}

TEST(Conditioning, RestToRestTaperZeroesMotionAtBothEndsAndKeepsTheMiddle) {
  const double dt = 1e-3, taper = 1.5;
  // Band-limited random motion with a large end displacement and velocity.
  auto a = band_limited_random(20000, dt, 0.3, 20.0, 5);
  for (double& v : a) v *= 2.0;
  const auto before = integrate_from_rest(a, dt);
  ASSERT_GT(std::fabs(before.velocity.back()), 1e-3);
  const auto c = rest_to_rest_taper(a, dt, taper);
  const auto m = integrate_from_rest(c, dt);
  EXPECT_EQ(c.front(), 0.0);
  EXPECT_NEAR(c.back(), 0.0, 1e-12);
  // O(dt^2) discretisation of (w d)'' against the integral.
  EXPECT_LT(std::fabs(m.velocity.back()), 1e-5 * peak_abs(m.velocity));
  EXPECT_LT(std::fabs(m.displacement.back()), 1e-5 * peak_abs(m.displacement));
  const auto lo = static_cast<std::size_t>(taper / dt) + 1;
  for (std::size_t i = lo; i + lo < a.size(); ++i) ASSERT_EQ(c[i], a[i]) << i;
  const auto e = end_motion(c, dt);
  EXPECT_LT(e.velocity_rel, 1e-5);
  EXPECT_LT(end_motion(a, dt).velocity_rel, 1.01);
  EXPECT_THROW((void)rest_to_rest_taper(a, dt, 11.0), std::invalid_argument);
  EXPECT_THROW((void)rest_to_rest_taper(a, dt, 0.0), std::invalid_argument);
}

// A record with a 0.15 Hz component too large for the stroke: the search returns the lowest
// corner (to its 0.5 % resolution) whose conditioned peaks fit the margin, and a corner just
// below it does not fit.
TEST(Conditioning, AutoCornerIsTheLowestThatFits) {
  const double dt = 0.01;
  auto a = sines(dt, 40.0, {{0.15, 0.25}, {2.0, 3.0}, {6.0, 2.0}});
  ConditioningOptions o;
  o.taper_s = 2.0;
  TableEnvelope env;
  env.max_displacement_m = 0.1;
  env.max_velocity_m_s = 1.0;
  const auto raw = motion_peaks(condition_record(a, dt, o), dt);
  ASSERT_GT(raw.displacement_m, env.margin * env.max_displacement_m);
  const AutoCorner ac = choose_highpass(a, dt, o, env);
  ASSERT_TRUE(ac.feasible);
  EXPECT_GT(ac.corner_hz, env.min_corner_hz);
  EXPECT_LT(ac.corner_hz, 1.0);
  EXPECT_LE(ac.peaks.displacement_m, env.margin * env.max_displacement_m);
  ConditioningOptions below = o;
  below.highpass_hz = ac.corner_hz / 1.01;
  EXPECT_GT(motion_peaks(condition_record(a, dt, below), dt).displacement_m,
            env.margin * env.max_displacement_m);
  EXPECT_LT(ac.evaluations, 20);

  env.max_displacement_m = 1e-5;  // no corner below 5 Hz makes 6 Hz at 2 m/s^2 fit
  const AutoCorner none = choose_highpass(a, dt, o, env);
  EXPECT_FALSE(none.feasible);
}

TEST(Conditioning, CostOfAScaleIsItsRelativeChange) {
  const double dt = 0.005;
  const auto a = sines(dt, 10.0, {{1.0, 1.0}, {7.0, 0.5}});
  std::vector<double> b = a;
  for (double& v : b) v *= 1.1;
  const auto c = conditioning_cost(a, b, dt, 0.5, 30.0);
  EXPECT_NEAR(c.rms_accel_change_rel, 0.1, 1e-12);
  EXPECT_NEAR(c.accel_difference_rms_rel, 0.1, 1e-12);
  EXPECT_NEAR(c.spectrum_change_max_rel, 0.1, 1e-9);
  const auto same = conditioning_cost(a, a, dt, 0.5, 30.0);
  EXPECT_EQ(same.spectrum_change_max_rel, 0.0);
}

// The two real records of tests/data (PEER .AT2, g): both fit the table at full scale after
// automatic conditioning, which neither does as recorded.
std::vector<double> read_at2(const std::string& path, double& dt) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  std::string line;
  for (int i = 0; i < 3; ++i) std::getline(f, line);
  std::getline(f, line);
  std::size_t npts = 0;
  if (line.find("NPTS=") != std::string::npos) {
    std::sscanf(line.c_str(), " NPTS= %zu, DT= %lf", &npts, &dt);
  } else {
    std::istringstream is(line);
    is >> npts >> dt;
  }
  std::vector<double> a;
  double g = 0;
  while (f >> g) a.push_back(g * 9.80665);
  if (a.size() != npts) throw std::runtime_error("bad AT2 " + path);
  return a;
}

TEST(Conditioning, BothRealRecordsFitAtFullScaleAfterAutoConditioning) {
  for (const char* name : {"elcentro-1940-ns.at2", "northridge-1994-rinaldi-228.at2"}) {
    double dt = 0;
    const auto a = read_at2(std::string(SHAKELAB_TEST_DATA_DIR) + "/" + name, dt);
    ConditioningOptions o;  // linear baseline, 1 s tapers
    TableEnvelope env;      // 0.14 m, 1.2 m/s, 90 % margin
    const AutoCorner ac = choose_highpass(a, dt, o, env);
    ASSERT_TRUE(ac.feasible) << name;
    o.highpass_hz = ac.corner_hz;
    const auto c = condition_record(a, dt, o);
    const auto p = motion_peaks(c, dt);
    EXPECT_LE(p.displacement_m, 0.126) << name;
    EXPECT_LE(p.velocity_m_s, 1.08) << name;
    EXPECT_LT(end_motion(c, dt).displacement_rel, 1e-3) << name;
    const auto cost = conditioning_cost(a, c, dt, 2 * ac.corner_hz, 0.45 / dt);
    std::printf(
        "%s: corner %.3f Hz, peak d %.4f m, v %.3f m/s, rms change %+.2f %%, "
        "Sa change above 2 fc at most %.1f %% (at %.2f Hz)\n",
        name, ac.corner_hz, p.displacement_m, p.velocity_m_s, 100 * cost.rms_accel_change_rel,
        100 * cost.spectrum_change_max_rel, cost.spectrum_change_at_hz);
  }
}

}  // namespace
}  // namespace shakelab::signal

// Feasibility prediction against closed forms: a rigid moving mass M with viscous damping C
// (IF = C + j w M exactly, perfect coherence) and the Table 1 hydraulics as the
// identification. Then the pressure force is M a + C v, the swept flow Aw v plus compression,
// and a reference beyond the valve's flow names the quantity that limits it.
#include "engine/jobs/prediction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/plant/plant_params.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::jobs {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kM = 5080.0, kC = 1000.0;

sysid::IdentificationResult rigid_mass() {
  const plant::PlantParams p;
  sysid::IdentificationResult r;
  for (double f = 0.05; f <= 100.0 + 1e-9; f += 0.05) {
    const std::complex<double> z(kC, 2 * kPi * f * kM);
    r.response.freq_hz.push_back(f);
    r.response.inv.push_back(z);
    r.response.frf.push_back(1.0 / z);
    r.response.af.push_back(std::complex<double>(0, 2 * kPi * f) / z);
    r.response.coherence.push_back(0.999);
  }
  const auto& h = p.hydraulic;
  r.hydraulics = {h.area_m2,     h.bulk_modulus_pa, h.flow_gain(),          h.rod_damping_ns_m,
                  h.rod_mass_kg, h.spool_gain_m_v,  h.spool_time_constant_s};
  return r;
}

// A 2 Hz sine made playable by the conditioning (0.3 Hz high-pass, 1 s rest-to-rest tapers).
std::vector<double> sine(double amp, double dt) {
  std::vector<double> a(static_cast<std::size_t>(8.0 / dt) + 1);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = amp * std::sin(2 * kPi * 2.0 * i * dt);
  signal::ConditioningOptions o;
  o.highpass_hz = 0.3;
  return signal::condition_record(a, dt, o);
}

const PredictedQuantity& q(const Prediction& p, const std::string& name) {
  for (const auto& x : p.quantities)
    if (x.name == name) return x;
  throw std::runtime_error("no quantity " + name);
}

TEST(Prediction, RigidMassForceFlowAndMotionMatchClosedForms) {
  const KnownPlant known = KnownPlant::from(plant::PlantParams{});
  const double dt = known.dt_s;
  const auto a = sine(5.0, dt);
  const auto m = signal::integrate_from_rest(a, dt);
  const Prediction p = predict_run(a, rigid_mass(), known, PredictionLimits{}, {1, 0.5, 0.25});
  double f_peak = 0, q_peak = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    f_peak = std::max(f_peak, std::abs(kM * a[i] + kC * m.velocity[i]));
    q_peak = std::max(q_peak, std::abs(5.9e-3 * m.velocity[i]));
  }
  EXPECT_NEAR(q(p, "displacement").peak, signal::peak_abs(m.displacement), 1e-12);
  EXPECT_NEAR(q(p, "velocity").peak, signal::peak_abs(m.velocity), 1e-12);
  EXPECT_NEAR(q(p, "force").peak, f_peak, 0.005 * f_peak);  // the drive's band edges
  // Compression flow (v0/beta * dP/dt / 2) is ~1 % of the swept flow at 2 Hz.
  EXPECT_NEAR(q(p, "flow").peak, q_peak, 0.02 * q_peak);
  EXPECT_EQ(q(p, "force").limit, 5.9e-3 * 28e6);
  EXPECT_TRUE(p.feasible);
  EXPECT_GT(p.max_feasible_level_db, 0.0);
  EXPECT_GT(p.tracking_error_rms_m_s2, 0.0);
  EXPECT_LT(p.tracking_error_rel, 0.05);
}

TEST(Prediction, RefusesWhatTheValveCannotDoAndFindsTheLargestLevel) {
  const KnownPlant known = KnownPlant::from(plant::PlantParams{});
  const double dt = known.dt_s;
  // 2 Hz at 40 m/s^2: 3.2 m/s, beyond the no-load valve velocity (2.26 m/s) and the 1.2 m/s
  // velocity limit, within the stroke.
  PredictionLimits lim;
  lim.interlocks.velocity_limit_m_s = 10.0;  // let the valve's own flow be what fails
  const auto id = rigid_mass();
  const Prediction p = predict_run(sine(40.0, dt), id, known, lim, {1, 0.5, 0.25});
  EXPECT_FALSE(p.feasible);
  EXPECT_TRUE(p.limiting == "flow" || p.limiting == "valve_command") << p.limiting;
  EXPECT_LT(q(p, p.limiting).margin, 0.0);
  EXPECT_LT(p.max_feasible_level_db, 0.0);
  // 203 kN of inertia force is beyond supply x area (165 kN): at the peak a chamber would sit
  // above supply pressure and the valve could pass no flow into it. That is no capacity at
  // all, an infinite ratio: the margin is -inf with the reason, not a made-up large number.
  const auto& flow = q(p, "flow");
  EXPECT_TRUE(std::isinf(flow.margin) && flow.margin < 0) << flow.margin;
  EXPECT_EQ(flow.limit, 0.0);
  EXPECT_NE(flow.reason.find("no capacity left at t = "), std::string::npos) << flow.reason;
  EXPECT_TRUE(q(p, "force").reason.empty() && std::isfinite(q(p, "force").margin));
  // At the level it names the prediction fits; a little above it does not.
  auto at = [&](double db) {
    auto a = sine(40.0, dt);
    for (double& v : a) v *= std::pow(10.0, db / 20.0);
    return predict_run(a, id, known, lim, {1, 0.5, 0.25});
  };
  EXPECT_TRUE(at(p.max_feasible_level_db).feasible);
  EXPECT_FALSE(at(p.max_feasible_level_db + 0.1).feasible);
}

}  // namespace
}  // namespace shakelab::jobs

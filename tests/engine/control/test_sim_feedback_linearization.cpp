// Feedback linearization in the simulator with the TRUE parameters (model.md, "How exact is
// it?"):
//  - spool set directly to Eq 19's y_des and held: the pressure-force derivative over the step
//    equals the desired one up to what changes within the step, O(dt);
//  - through the spool inversion (Eq 20 with BDF4) and a command held over each step: within
//    the half-step lag, ~pi f dt relative (1.3 % at 40 Hz, 2.5 % at 80 Hz).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/control/complementary_filter.hpp"
#include "engine/control/feedback_linearization.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/io/simulated_plant.hpp"
#include "true_fl_params.hpp"

namespace shakelab::control {
namespace {

constexpr double kPi = std::numbers::pi;

using testing::true_fl;

// Desired pressure force F = A w(t) sin(2 pi f t), w a 50 ms cosine fade-in; dp_des = dF/dt
// analytically. Zero initial force and a zero-mean sine keep the table's drift to millimetres.
struct Desired {
  double f, amp_n;
  double operator()(double t) const {
    const double w = 2 * kPi * f;
    const double fade = t < 0.05 ? 0.5 * (1 - std::cos(kPi * t / 0.05)) : 1.0;
    const double dfade = t < 0.05 ? 0.5 * kPi / 0.05 * std::sin(kPi * t / 0.05) : 0.0;
    return amp_n * (fade * w * std::cos(w * t) + dfade * std::sin(w * t));
  }
};

struct Rel {
  double err2 = 0, ref2 = 0;
  void add(double err, double ref) {
    err2 += err * err;
    ref2 += ref * ref;
  }
  double value() const { return std::sqrt(err2 / ref2); }
};

TEST(FeedbackLinearizationInSimulator, SpoolSetDirectlyImposesDesiredDerivative) {
  // The spool is placed at Eq 19's y_des and held over the step (voltage y/C_sp: dy/dt = 0).
  // At t_n the imposed derivative is exactly the desired one; over the step it drifts with
  // the state (mostly F2 through the velocity), so the step average is the trapezoid of the
  // instantaneous derivative at t_n (= desired) and at t_n+1 with the same spool — to O(dt^2).
  for (double f : {10.0, 40.0, 80.0}) {
    plant::PlantParams pp;
    io::SimulatedPlant plant(pp);
    const FlParams p = true_fl(pp);
    const double dt = pp.dt_s;
    const Desired des{f, f < 20 ? 1e4 : 2e4};
    double prev_y = 0.0;
    Rel trap, raw;
    for (int n = 0; n < 3000; ++n) {
      const double t = n * dt;
      plant::PlantState s = plant.true_state();
      const double want = des(t);
      const double y = fl_spool_demand(
          p, fl_terms(p, prev_y >= 0, s.table_x_m(), s.table_v_m_s(), s.p1_pa, s.p2_pa), want);
      s.spool_m = y;
      plant.set_true_state(s);
      plant.write(y / p.spool_gain_m_v);
      const double f0 = p.area_m2 * (s.p1_pa - s.p2_pa);
      plant.advance();
      const auto& s1 = plant.true_state();
      const double got = (p.area_m2 * (s1.p1_pa - s1.p2_pa) - f0) / dt;
      const FlTerms end = fl_terms(p, y >= 0, s1.table_x_m(), s1.table_v_m_s(), s1.p1_pa, s1.p2_pa);
      const double at_end = y * end.f1 + end.f2;
      prev_y = y;
      if (t > 0.1) {
        trap.add(got - 0.5 * (want + at_end), want);
        raw.add(got - want, want);
      }
    }
    // O(dt^2) against the trapezoid (measured 2.7e-4 to 8.6e-4 of the desired rms, the
    // largest at 10 Hz where the velocity term F2 dominates y F1); 2e-3 leaves room for the
    // plant's RK4 and its orifice regularisation near zero pressure drop.
    EXPECT_LT(trap.value(), 2e-3) << f << " Hz";
    // Against the desired value itself the difference is the O(dt) drift within the step:
    // present (so the trapezoid check above is not vacuous) but small.
    EXPECT_GT(raw.value(), 10 * trap.value()) << f << " Hz";
    EXPECT_LT(raw.value(), 0.05) << f << " Hz";
  }
}

TEST(FeedbackLinearizationInSimulator, ThroughSpoolInversionWithinHalfStepLag) {
  for (double f : {10.0, 40.0, 80.0}) {
    plant::PlantParams pp;
    io::SimulatedPlant plant(pp);
    FlTvcOptions o;
    o.tvc_enabled = false;
    FlTvcController c(true_fl(pp), o);
    const double dt = pp.dt_s;
    ComplementaryVelocityFilter velocity(dt, 2.0);  // the loop's estimate, as rt::JobRunner
    const double aw = pp.hydraulic.area_m2;
    const Desired des{f, f < 20 ? 1e4 : 2e4};
    Rel centred, lag_model;
    for (int n = 0; n < 3000; ++n) {
      const double t = n * dt;
      Setpoint sp;
      sp.dp_des_n_s = des(t);
      const auto m = plant.read();
      const double f0 = aw * (m.p1_pa - m.p2_pa);
      plant.write(c.update(m, velocity.update(m.x_m, m.a_m_s2), sp));
      plant.advance();
      const auto m1 = plant.read();
      const double got = (aw * (m1.p1_pa - m1.p2_pa) - f0) / dt;
      // The step average is centred on t_n + dt/2: compare with the desired there.
      const double want_mid = 0.5 * (des(t) + des(t + dt));
      // Half a step of spool lag costs (dt/2) dy_des/dt F1 of force derivative.
      const FlTerms tm = fl_terms(c.params(), true, m.x_m, c.last().v_hat_m_s, m.p1_pa, m.p2_pa);
      const double predicted_lag = 0.5 * dt * c.last().dy_des_m_s * tm.f1;
      if (t > 0.1) {
        centred.add(got - want_mid, want_mid);
        lag_model.add(got - (want_mid - predicted_lag), want_mid);
      }
    }
    // The error is the half-step lag of Eq 20 with a held command: the lag model explains it
    // to within a fifth of itself (measured: 3-10 % left), and it stays a few percent
    // (measured 0.5 % at 40 Hz, 2.1 % at 80 Hz; 4.6 % at 10 Hz where the spool mostly
    // compensates the velocity term F2, whose lag counts against a small desired derivative).
    EXPECT_LT(lag_model.value(), 0.2 * centred.value()) << f << " Hz";
    EXPECT_LT(centred.value(), 0.06) << f << " Hz";
    std::printf("%g Hz: through Eq 20, relative error %.4f (lag model leaves %.5f)\n", f,
                centred.value(), lag_model.value());
  }
}

}  // namespace
}  // namespace shakelab::control

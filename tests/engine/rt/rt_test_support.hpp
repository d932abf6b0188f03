#pragma once
// Test doubles for the real-time loop: a small rigid-table hydraulic plant (independent of
// the production SimulatedPlant, so these tests check the loop, not the plant), a
// fault-injecting Plant decorator, and trivial controllers. None of this is a control law.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "engine/control/cycle_controller.hpp"
#include "engine/io/plant.hpp"
#include "engine/io/simulation_truth.hpp"
#include "engine/rt/job.hpp"

namespace shakelab::rt::testing {

/// Rigid 5080 kg table on a critically lapped valve-controlled actuator (paper Table 1
/// figures), matched flows from pressures symmetric about Ps/2: y' = (C_sp*u - y)/tau,
/// Q = g*y*sqrt(Ps/2 - sgn(y)*dP/2), dP' = beta*(1/(v0 + Aw x) + 1/(v0 - Aw x))*(Q - Aw*v),
/// M*v' = Aw*dP - Cp*v (the oil column stiffens towards the end stops as the real one does).
/// Noise-free; offers its true acceleration (io::SimulationTruth, equal to the measured one)
/// and its true state for the tests' final checks.
class ToyPlant : public io::Plant, public io::SimulationTruth {
 public:
  static constexpr double kDt = 1e-4, kAw = 5.9e-3, kBeta = 1.5e9, kV0 = 8.86e-4;
  static constexpr double kPs = 28e6, kCp = 1e3, kMass = 5080.0, kTau = 1e-2, kCsp = 1.8e-4;
  static constexpr double kG = 1.9797e-3, kUmax = 10.0;
  static constexpr double kEndStop = kV0 / kAw;  // 0.1502 m

  void reset() override { *this = ToyPlant{}; }
  io::Measurements read() const noexcept override {
    io::Measurements m;
    m.t_s = t_;
    m.x_m = x_;
    m.a_m_s2 = accel();
    m.spool_m = y_;
    m.p1_pa = kPs / 2 + dp_ / 2;
    m.p2_pa = kPs / 2 - dp_ / 2;
    m.ps_pa = kPs;
    m.pr_pa = 0.0;
    m.load_cell_n = 0.0;
    m.valve_cmd_v = u_;
    return m;
  }
  void write(double valve_v) noexcept override { u_ = std::clamp(valve_v, -kUmax, kUmax); }
  void advance() noexcept override {
    constexpr int kSub = 4;
    const double h = kDt / kSub;
    for (int i = 0; i < kSub; ++i) {
      y_ += h * (kCsp * u_ - y_) / kTau;
      const double s = y_ >= 0 ? 1.0 : -1.0;
      const double q = kG * y_ * std::sqrt(std::max(kPs / 2 - s * dp_ / 2, 0.0));
      const double v1 = std::max(kV0 + kAw * x_, 0.05 * kV0), v2 = std::max(kV0 - kAw * x_, 0.05 * kV0);
      dp_ += h * kBeta * (1 / v1 + 1 / v2) * (q - kAw * v_);
      v_ += h * accel();
      x_ += h * v_;
    }
    t_ += kDt;
    max_abs_x_ = std::max(max_abs_x_, std::abs(x_));
    if (std::abs(x_) >= kEndStop) hit_end_stop_ = true;
  }
  double dt_s() const noexcept override { return kDt; }
  io::PlantKind kind() const noexcept override { return kind_; }
  double true_table_accel_m_s2() const noexcept override { return accel(); }
  bool sensor_noise_enabled() const noexcept override { return false; }

  /// Moving steadily at v from x (spool open for the flow, force balancing the friction).
  void set_state(double x_m, double v_m_s) {
    x_ = x_m;
    v_ = v_m_s;
    y_ = kAw * v_m_s / (kG * std::sqrt(kPs / 2));
    u_ = y_ / kCsp;
    dp_ = kCp * v_m_s / kAw;
  }
  double true_x() const { return x_; }
  double true_v() const { return v_; }
  double max_abs_x() const { return max_abs_x_; }
  bool hit_end_stop() const { return hit_end_stop_; }
  void set_kind(io::PlantKind k) { kind_ = k; }

 private:
  double accel() const noexcept { return (kAw * dp_ - kCp * v_) / kMass; }
  double t_ = 0, x_ = 0, v_ = 0, dp_ = 0, y_ = 0, u_ = 0;
  double max_abs_x_ = 0;
  bool hit_end_stop_ = false;
  io::PlantKind kind_ = io::PlantKind::kSimulated;
};

/// Wraps a plant and corrupts what it reports from `after_s` of plant time on. Passes the
/// inner plant's truth through, and counts as noisy (a faulty sensor on a real table: the
/// frozen check applies).
class FaultInjectingPlant : public io::Plant, public io::SimulationTruth {
 public:
  struct Faults {
    double after_s = std::numeric_limits<double>::infinity();
    double p1_offset_pa = 0.0;  ///< pressure fault
    bool nan_accel = false;     ///< sensor NaN
    bool nan_x = false;
    bool freeze_x = false;      ///< x repeats its last value bit for bit
    bool freeze_a = false;
    double sleep_s = 0.0;       ///< advance() sleeps this long (deadline loss)
    double until_s = std::numeric_limits<double>::infinity();  ///< faults end here
  };
  FaultInjectingPlant(io::Plant& inner, Faults f) : inner_(inner), f_(f) {}
  void reset() override { inner_.reset(); }
  io::Measurements read() const noexcept override {
    io::Measurements m = inner_.read();
    if (!active(m.t_s)) {
      frozen_x_ = m.x_m;
      frozen_a_ = m.a_m_s2;
      return m;
    }
    m.p1_pa += f_.p1_offset_pa;
    if (f_.nan_accel) m.a_m_s2 = std::numeric_limits<double>::quiet_NaN();
    if (f_.nan_x) m.x_m = std::numeric_limits<double>::quiet_NaN();
    if (f_.freeze_x) m.x_m = frozen_x_;
    if (f_.freeze_a) m.a_m_s2 = frozen_a_;
    return m;
  }
  void write(double v) noexcept override { inner_.write(v); }
  void advance() noexcept override {
    if (f_.sleep_s > 0 && active(inner_.read().t_s)) {
      std::this_thread::sleep_for(std::chrono::duration<double>(f_.sleep_s));
    }
    inner_.advance();
  }
  double dt_s() const noexcept override { return inner_.dt_s(); }
  io::PlantKind kind() const noexcept override { return inner_.kind(); }
  double true_table_accel_m_s2() const noexcept override {
    const auto* t = dynamic_cast<const io::SimulationTruth*>(&inner_);
    return t != nullptr ? t->true_table_accel_m_s2() : 0.0;
  }
  bool sensor_noise_enabled() const noexcept override { return true; }

 private:
  bool active(double t) const noexcept { return t >= f_.after_s && t < f_.until_s; }
  io::Plant& inner_;
  Faults f_;
  mutable double frozen_x_ = 0.0;
  mutable double frozen_a_ = 0.0;
};

/// Plays the setpoint's feed-forward voltage (the open-loop kind).
class FeedForwardOnly : public control::CycleController {
 public:
  void reset() noexcept override { updates = 0; }
  double update(const io::Measurements&, double, const control::Setpoint& sp) noexcept override {
    ++updates;
    return sp.u_ff_v;
  }
  long updates = 0;
};

/// Feed-forward plus a three-term loop on displacement towards d_ref (with a on a_ref for
/// the oil column's damping), on the loop's velocity estimate: a stand-in for a controller
/// that closes a displacement loop (a TVC) in these tests. Not a production control law.
class DisplacementPd : public control::CycleController {
 public:
  explicit DisplacementPd(double kp = 20.0, double kd = 1.0, double ka = 0.1)
      : kp_(kp), kd_(kd), ka_(ka) {}
  void reset() noexcept override {}
  double update(const io::Measurements& m, double v, const control::Setpoint& sp) noexcept override {
    return sp.u_ff_v + kp_ * (sp.d_ref_m - m.x_m) + kd_ * (sp.v_ref_m_s - v) +
           ka_ * (sp.a_ref_m_s2 - m.a_m_s2);
  }

 private:
  double kp_, kd_, ka_;
};

/// Always answers `u` volts.
class ConstantCommand : public control::CycleController {
 public:
  explicit ConstantCommand(double u) : u_(u) {}
  void reset() noexcept override {}
  double update(const io::Measurements&, double, const control::Setpoint&) noexcept override {
    return u_;
  }

 private:
  double u_;
};

/// A prepared run of `n` setpoints produced by f(t).
template <typename F>
std::unique_ptr<Job> make_job(std::uint64_t id, std::size_t n, F f,
                              std::unique_ptr<control::CycleController> c) {
  auto job = std::make_unique<Job>();
  job->id = id;
  job->controller = std::move(c);
  job->setpoints.resize(n);
  for (std::size_t i = 0; i < n; ++i) job->setpoints[i] = f(static_cast<double>(i) * ToyPlant::kDt);
  job->limits.frozen_cycles = 0;  // noise-free plant
  return job;
}

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace shakelab::rt::testing

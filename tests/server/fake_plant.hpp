#pragma once
// A plant for the scheduler's tests: no hydraulics, the table moves at k * u (m/s per volt),
// with steady chamber pressures. It offers no io::SimulationControl, like a hardware driver; its
// kind is "simulated" unless told (a hardware kind makes the loop refuse fast pacing). reset() runs
// on the loop thread at the start of every job (a job's on_start); while the gate is closed it
// waits there, so a test can hold a job just before its first cycle.
#include <atomic>
#include <condition_variable>
#include <mutex>

#include "engine/io/plant.hpp"

namespace shakelab::server::testing {

class FakePlant final : public io::Plant {
 public:
  static constexpr double kGain_m_s_v = 0.05;
  explicit FakePlant(io::PlantKind kind = io::PlantKind::kSimulated) : kind_(kind) {}

  void reset() override {
    std::unique_lock lk(mu_);
    ++resets_;
    cv_.notify_all();
    cv_.wait(lk, [&] { return open_; });
    x_ = v_ = a_ = t_ = 0.0;
    u_ = 0.0;
  }
  [[nodiscard]] io::Measurements read() const noexcept override {
    io::Measurements m;
    m.t_s = t_;
    m.x_m = x_;
    m.a_m_s2 = a_;
    m.p1_pa = m.p2_pa = 14e6;
    m.ps_pa = 28e6;
    m.valve_cmd_v = u_;
    return m;
  }
  void write(double valve_v) noexcept override {
    u_ = valve_v < -10 ? -10 : valve_v > 10 ? 10 : valve_v;
  }
  void advance() noexcept override {
    const double v = kGain_m_s_v * u_;
    a_ = (v - v_) / kDt;
    v_ = v;
    x_ += v * kDt;
    t_ += kDt;
  }
  [[nodiscard]] double dt_s() const noexcept override { return kDt; }
  [[nodiscard]] io::PlantKind kind() const noexcept override { return kind_; }

  /// Closes the gate: the next job waits in reset() until open().
  void close() {
    std::lock_guard lk(mu_);
    open_ = false;
  }
  void open() {
    {
      std::lock_guard lk(mu_);
      open_ = true;
    }
    cv_.notify_all();
  }
  /// Waits until `n` jobs have reached reset() (the gate).
  void wait_resets(int n) {
    std::unique_lock lk(mu_);
    cv_.wait(lk, [&] { return resets_ >= n; });
  }

 private:
  static constexpr double kDt = 1e-4;
  io::PlantKind kind_;
  double x_ = 0, v_ = 0, a_ = 0, t_ = 0, u_ = 0;
  std::mutex mu_;
  std::condition_variable cv_;
  bool open_ = true;
  int resets_ = 0;
};

}  // namespace shakelab::server::testing

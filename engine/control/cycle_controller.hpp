#pragma once
/// @file The per-cycle controller the real-time loop calls: measurements, the cycle's velocity
/// estimate and a setpoint in, servovalve voltage out. Implementations allocate in their
/// constructor only.
#include "engine/control/setpoint.hpp"
#include "engine/io/measurements.hpp"

namespace shakelab::control {

class CycleController {
 public:
  virtual ~CycleController() = default;
  /// Clears internal state (filters, histories) before a job. RT-safe.
  virtual void reset() noexcept = 0;
  /// Servovalve command for this cycle (the plant saturates it). `velocity_m_s` is the cycle's
  /// one table-velocity estimate (rt::JobRunner's complementary filter of x and a), the same
  /// the interlocks and the stop see. RT-safe: no allocation, no locks, no I/O.
  [[nodiscard]] virtual double update(const io::Measurements& m, double velocity_m_s,
                                      const Setpoint& sp) noexcept = 0;
};

}  // namespace shakelab::control

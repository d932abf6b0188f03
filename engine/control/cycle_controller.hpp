#pragma once
/// @file The per-cycle controller the real-time loop calls: measurements + setpoint in,
/// servovalve voltage out. Implementations allocate in their constructor only.
#include "engine/control/setpoint.hpp"
#include "engine/io/measurements.hpp"

namespace shakelab::control {

class CycleController {
 public:
  virtual ~CycleController() = default;
  /// Clears internal state (filters, histories) before a job. RT-safe.
  virtual void reset() noexcept = 0;
  /// Servovalve command for this cycle (the plant saturates it). RT-safe: no allocation,
  /// no locks, no I/O.
  [[nodiscard]] virtual double update(const io::Measurements& m, const Setpoint& sp) noexcept = 0;
  /// Replaces the TVC gains between cycles (mailbox command). RT-safe. Default: ignored.
  virtual void set_tvc_gains(double /*kd*/, double /*kv*/, double /*ka*/) noexcept {}
};

}  // namespace shakelab::control

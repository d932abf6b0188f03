#pragma once
/// @file What a simulated plant can tell about itself that no sensor would: the truth behind
/// its measurements. A plant offers it by also implementing this interface (SimulatedPlant
/// does; a hardware plant does not). The loop records the truth next to the measurements for
/// off-line analysis, and decides from it which sensor checks apply; it never reaches a
/// controller, which sees io::Plant::read() only.

namespace shakelab::io {

class SimulationTruth {
 public:
  virtual ~SimulationTruth() = default;
  /// True table acceleration at the present sample (the instant of Plant::read()), m/s^2.
  /// RT-safe.
  [[nodiscard]] virtual double true_table_accel_m_s2() const noexcept = 0;
  /// Whether the sensors carry noise. A noise-free simulated sensor legitimately repeats its
  /// reading bit for bit (a table at rest, a tiny reference), which a real one never does.
  /// RT-safe.
  [[nodiscard]] virtual bool sensor_noise_enabled() const noexcept = 0;
};

}  // namespace shakelab::io

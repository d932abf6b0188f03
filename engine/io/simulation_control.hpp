#pragma once
/// @file What only a simulator can do, reached through this small interface so that nothing
/// above the engine names the simulator: choose the electrical noise of a scenario. A hardware
/// plant does not implement it; the server then answers 409 to a request that asks for
/// simulation options (CONTRACT.md). Not real-time code: call between jobs (a job's on_start).
#include <cstdint>

namespace shakelab::io {

/// Electrical noise of a scenario: off, or gaussian of rms sensors.noise_rms_v per sample.
struct NoiseSettings {
  bool enabled = false;
  std::uint64_t seed = 1;
};

class SimulationControl {
 public:
  virtual ~SimulationControl() = default;
  /// Changes the noise of the scenario and restarts its sequence from the seed. Not RT.
  virtual void set_noise(NoiseSettings noise) noexcept = 0;
  [[nodiscard]] virtual NoiseSettings noise() const noexcept = 0;
};

}  // namespace shakelab::io

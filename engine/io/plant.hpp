#pragma once
/// @file The one interface between a controller and a shake table: read sensors, write the
/// servovalve command, advance one cycle. SimulatedPlant implements it; a hardware driver
/// would implement the same interface. Nothing above this interface may see a simulator's
/// true state.
#include "engine/io/measurements.hpp"

namespace shakelab::io {

enum class PlantKind { kSimulated, kHardware };
/// "simulated" | "hardware": what /health and /table report.
[[nodiscard]] constexpr const char* to_string(PlantKind k) noexcept {
  return k == PlantKind::kSimulated ? "simulated" : "hardware";
}

class Plant {
 public:
  virtual ~Plant() = default;
  /// Puts the plant at rest at mid-stroke (simulator) or verifies it is there (hardware).
  /// Not real-time safe.
  virtual void reset() = 0;
  /// Latest sensor sample. RT-safe, allocation-free; repeated calls within a cycle agree.
  [[nodiscard]] virtual Measurements read() const noexcept = 0;
  /// Servovalve voltage for the coming cycle; saturated to the valve's input limit. RT-safe.
  virtual void write(double valve_v) noexcept = 0;
  /// Moves on one control period with the written command held. RT-safe.
  virtual void advance() noexcept = 0;
  [[nodiscard]] virtual double dt_s() const noexcept = 0;
  [[nodiscard]] virtual PlantKind kind() const noexcept = 0;
  /// Whether the loop may run this plant unpaced, in simulated time (Pacing::kFast): the
  /// simulator can, hardware cannot, except an emulator driven in lockstep (UdpPlant).
  [[nodiscard]] virtual bool supports_fast_pacing() const noexcept {
    return kind() == PlantKind::kSimulated;
  }
};

}  // namespace shakelab::io

#pragma once
/// @file SimulatedPlant: the nonlinear model of Section 2 behind the io::Plant interface, with
/// the electrical noise of Table 1 on every sensor and on the servovalve input.
#include <cstdint>

#include "engine/io/gaussian_rng.hpp"
#include "engine/io/measurements.hpp"
#include "engine/io/plant.hpp"
#include "engine/io/simulation_control.hpp"
#include "engine/io/simulation_truth.hpp"
#include "engine/plant/plant_model.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/plant/plant_state.hpp"

namespace shakelab::io {

/// Simulated shake table.
///
/// Noise: each cycle advance() draws one gaussian voltage per channel, times the channel's
/// gain: x (g_dis), a (g_acc), spool (g_sp), P1, P2, PS, PR (g_press) and the servovalve
/// input (g_sv). The valve noise drawn at the end of cycle k is the one the valve sees
/// during cycle k+1, added to the (saturated) command and saturated again.
///
/// Load cell F_p (Eq 22): F_p = mp a - (P1 - P2) Aw + Cp xdot. With sensors.force_gain_n_v = 0
/// it is computed from the *measured* a, P1, P2 (so it carries their noise, as a signal built
/// from the other sensors would) and the true rod velocity (no velocity sensor exists); with
/// force_gain_n_v > 0 it is a load cell of its own: the true F_p plus noise times that gain.
///
/// Measured acceleration is the true table acceleration at the end of the step (Eq 9
/// evaluated at the new state), plus noise.
class SimulatedPlant final : public Plant, public SimulationControl, public SimulationTruth {
 public:
  /// Throws std::invalid_argument on bad parameters. Starts at rest (reset()).
  explicit SimulatedPlant(const plant::PlantParams& params, NoiseSettings noise = {});

  void reset() override;
  [[nodiscard]] Measurements read() const noexcept override { return meas_; }
  void write(double valve_v) noexcept override;
  void advance() noexcept override;
  [[nodiscard]] double dt_s() const noexcept override { return model_.dt_s; }
  [[nodiscard]] PlantKind kind() const noexcept override { return PlantKind::kSimulated; }

  /// Changes the noise of the scenario and restarts its sequence from the seed; redraws the
  /// current sample's noise. Not RT (call between runs).
  void set_noise(NoiseSettings noise) noexcept override;
  [[nodiscard]] NoiseSettings noise() const noexcept override { return noise_; }

  /// For tests and offline analysis only: nothing above io::Plant may use these.
  [[nodiscard]] const plant::PlantState& true_state() const noexcept { return state_; }
  [[nodiscard]] const plant::PlantModel& model() const noexcept { return model_; }
  [[nodiscard]] const plant::PlantParams& params() const noexcept { return params_; }
  /// True table acceleration at the current state, m/s^2 (io::SimulationTruth).
  [[nodiscard]] double true_table_accel_m_s2() const noexcept override { return true_accel_m_s2_; }
  [[nodiscard]] bool sensor_noise_enabled() const noexcept override { return noise_.enabled; }
  /// Voltage the valve saw over the last step (command + noise, saturated).
  [[nodiscard]] double valve_input_v() const noexcept { return last_valve_input_v_; }
  /// Replaces the state (tests: start from a chosen condition). Recomputes the measurements.
  void set_true_state(const plant::PlantState& state) noexcept;

 private:
  void draw_noise() noexcept;
  void refresh_derivative() noexcept;
  void update_measurements() noexcept;

  plant::PlantParams params_;
  plant::PlantModel model_;
  plant::PlantState state_;
  /// Derivative at state_ (kept valid by every state change): the measured acceleration and
  /// the next step's first RK4 stage.
  plant::PlantStateDerivative deriv_;
  NoiseSettings noise_;
  GaussianRng rng_;
  double t_s_ = 0.0;
  long long cycles_ = 0;
  double cmd_v_ = 0.0;  ///< written command after saturation
  double last_valve_input_v_ = 0.0;
  double true_accel_m_s2_ = 0.0;
  // Noise of the current sample, in physical units.
  /// rms * gain per channel, precomputed: the draw is scale * N(0,1) (same product as before).
  struct Scale {
    double x = 0, a = 0, spool = 0, p = 0, valve = 0, force = 0;
  } scale_;
  struct Noise {
    double x = 0, a = 0, spool = 0, p1 = 0, p2 = 0, ps = 0, pr = 0, force = 0, valve = 0;
  } n_;
  Measurements meas_;
};

}  // namespace shakelab::io

#include "engine/io/simulated_plant.hpp"

#include <algorithm>

#include "engine/plant/dynamics.hpp"

namespace shakelab::io {

SimulatedPlant::SimulatedPlant(const plant::PlantParams& params, NoiseSettings noise)
    : params_(params), model_(plant::make_plant_model(params)), noise_(noise), rng_(noise.seed) {
  const auto& g = params_.sensors;
  const double rms = g.noise_rms_v;
  scale_.x = rms * g.displacement_gain_m_v;
  scale_.a = rms * g.accel_gain_m_s2_v;
  scale_.spool = rms * g.spool_gain_m_v;
  scale_.p = rms * g.pressure_gain_pa_v;
  scale_.valve = rms * g.valve_gain_v_v;
  scale_.force = rms * g.force_gain_n_v;
  reset();
}

void SimulatedPlant::reset() {
  state_ = plant::rest_state(model_);
  t_s_ = 0.0;
  cycles_ = 0;
  cmd_v_ = 0.0;
  last_valve_input_v_ = 0.0;
  rng_.seed(noise_.seed);
  draw_noise();
  refresh_derivative();
  update_measurements();
}

void SimulatedPlant::refresh_derivative() noexcept {
  deriv_ = plant::derivative(model_, state_, 0.0);
}

void SimulatedPlant::set_noise(NoiseSettings noise) noexcept {
  noise_ = noise;
  rng_.seed(noise_.seed);
  draw_noise();
  update_measurements();
}

void SimulatedPlant::set_true_state(const plant::PlantState& state) noexcept {
  state_ = state;
  refresh_derivative();
  update_measurements();
}

void SimulatedPlant::write(double valve_v) noexcept {
  cmd_v_ = std::clamp(valve_v, -model_.valve_limit_v, model_.valve_limit_v);
}

void SimulatedPlant::advance() noexcept {
  const double u = std::clamp(cmd_v_ + n_.valve, -model_.valve_limit_v, model_.valve_limit_v);
  last_valve_input_v_ = u;
  // The next sample's noise does not depend on the state (same draws, same order): drawn before
  // the step, its instructions retire while the step's dependency chain (square roots, the
  // chamber division) runs, instead of standing between the step and the controller.
  draw_noise();
  plant::step(model_, state_, u, deriv_);  // leaves deriv_ at the new state
  ++cycles_;
  // Time from the cycle count, so it does not drift by rounding over long runs.
  t_s_ = static_cast<double>(cycles_) * model_.dt_s;
  update_measurements();
}

void SimulatedPlant::draw_noise() noexcept {
  if (!noise_.enabled) {
    n_ = Noise{};
    return;
  }
  // Same draws in the same order as ever: (rms * gain) * N(0,1), the product precomputed.
  n_.x = scale_.x * rng_.normal();
  n_.a = scale_.a * rng_.normal();
  n_.spool = scale_.spool * rng_.normal();
  n_.p1 = scale_.p * rng_.normal();
  n_.p2 = scale_.p * rng_.normal();
  n_.ps = scale_.p * rng_.normal();
  n_.pr = scale_.p * rng_.normal();
  n_.valve = scale_.valve * rng_.normal();
  n_.force = params_.sensors.force_gain_n_v > 0.0 ? scale_.force * rng_.normal() : 0.0;
}

void SimulatedPlant::update_measurements() noexcept {
  // deriv_ is the derivative at state_: its acceleration is Eq 9 at the new state.
  const double a_true = deriv_.v_m_s[0];
  true_accel_m_s2_ = a_true;
  const double v = state_.v_m_s[0];
  Measurements m;
  m.t_s = t_s_;
  m.x_m = state_.x_m[0] + n_.x;
  m.a_m_s2 = a_true + n_.a;
  m.spool_m = state_.spool_m + n_.spool;
  m.p1_pa = state_.p1_pa + n_.p1;
  m.p2_pa = state_.p2_pa + n_.p2;
  m.ps_pa = model_.supply_pa + n_.ps;
  m.pr_pa = model_.return_pa + n_.pr;
  const double mp = model_.rod_mass_kg;
  const double aw = model_.area_m2;
  const double cp = model_.rod_damping_ns_m;
  if (params_.sensors.force_gain_n_v > 0.0) {
    m.load_cell_n = mp * a_true - (state_.p1_pa - state_.p2_pa) * aw + cp * v + n_.force;  // Eq 22
  } else {
    m.load_cell_n = mp * m.a_m_s2 - (m.p1_pa - m.p2_pa) * aw + cp * v;  // Eq 22, measured inputs
  }
  m.valve_cmd_v = cmd_v_;
  meas_ = m;
}

}  // namespace shakelab::io

#pragma once
/// @file Parameters of the shake-table plant (paper Section 2, Table 1). SI units throughout.
/// Plain aggregates: the defaults are Table 1, the config file overrides any of them.

namespace shakelab::plant {

/// Servovalve and actuator (Eqs 1-8).
struct HydraulicParams {
  double area_m2 = 5.9e-3;                ///< Aw, effective piston area
  double bulk_modulus_pa = 1.5e9;         ///< beta (both chambers)
  double discharge_coeff = 0.611;         ///< Cd
  double port_gradient_m = 6.6797e-2;     ///< K_sp, passage area per spool displacement (m^2/m)
  double fluid_density_kg_m3 = 850.0;     ///< rho
  double supply_pressure_pa = 28e6;       ///< Ps
  double return_pressure_pa = 0.0;        ///< PR
  double chamber_volume_m3 = 8.86e-4;     ///< v0 (each chamber at mid-stroke)
  double rod_damping_ns_m = 1.0e3;        ///< Cp, viscous friction piston/sleeve and rod/bearings
  double rod_mass_kg = 80.0;              ///< mp
  double spool_time_constant_s = 1.0e-2;  ///< tau_sp (Eq 1)
  double spool_gain_m_v = 1.8e-4;         ///< C_sp (Eq 1)
  double valve_input_limit_v = 10.0;      ///< servovalve input saturation, +/-
  // Leakage (Eqs 6-7); the paper neglects them, so they default to zero.
  double leak_cross_m3_s_pa = 0.0;     ///< Cl12
  double leak_bearing1_m3_s_pa = 0.0;  ///< C1B
  double leak_bearing2_m3_s_pa = 0.0;  ///< C2B
  double bearing1_pressure_pa = 0.0;   ///< PB1
  double bearing2_pressure_pa = 0.0;   ///< PB2
  // Added by the plant (issue 3): numerical/physical limits the paper leaves implicit.
  /// Orifice laminar-transition pressure p_tr: sgn(dp)*sqrt|dp| is exact for |dp| >= p_tr
  /// and replaced by a C1 odd cubic inside (0.7 % of Ps by default). Bounds the infinite
  /// slope of sqrt at dp = 0 so that a chamber stalled at supply or return pressure does not
  /// chatter in the explicit integrator.
  double orifice_transition_pa = 2.0e5;
  /// Chamber pressures are clamped at or above this (cavitation / vapour pressure), Pa.
  double cavitation_pressure_pa = 0.0;

  /// g = Cd * K_sp * sqrt(2 / rho): flow per metre of spool per sqrt(Pa).
  [[nodiscard]] double flow_gain() const;
  /// Half stroke to the end stops, v0 / Aw.
  [[nodiscard]] double end_stop_m() const { return chamber_volume_m3 / area_m2; }
};

/// Table plus a shear building of identical storeys (Eq 9).
struct StructureParams {
  double table_mass_kg = 3000.0;           ///< Mt
  int storeys = 2;                         ///< number of identical storeys (paper: 2)
  double storey_mass_kg = 1000.0;          ///< Ms
  double storey_stiffness_n_m = 3.9478e6;  ///< K
  double modal_damping_ratio = 0.05;  ///< zeta of every flexible mode; rigid-body mode undamped
  double rail_friction_n = 0.0;       ///< F_fr,g, Coulomb amplitude (sign of table velocity)
  /// Added by the plant (issue 3): velocity below which the Coulomb friction is smoothed,
  /// F = F_fr * v / sqrt(v^2 + v_s^2).
  double rail_friction_velocity_m_s = 1e-3;
};

/// Sensor gains (physical unit per volt) and electrical noise (Table 1).
struct SensorParams {
  double accel_gain_m_s2_v = 9.81;       ///< g_acc
  double displacement_gain_m_v = 0.015;  ///< g_dis
  double pressure_gain_pa_v = 4e6;       ///< g_press (P1, P2, PS, PR)
  double spool_gain_m_v = 1.8e-4;        ///< g_sp: 10 %/V of the 1.8 mm full spool stroke
  double valve_gain_v_v = 1.0;           ///< g_sv, noise on the servovalve input
  double force_gain_n_v = 0.0;  ///< load cell: 0 means derived from Eq 22 without noise of its own
  double noise_rms_v = 2.8e-3;  ///< u_n,rms; gaussian, per sample
};

struct PlantParams {
  HydraulicParams hydraulic;
  StructureParams structure;
  SensorParams sensors;
  double dt_s = 1e-4;  ///< fixed integration step = control period
};

}  // namespace shakelab::plant

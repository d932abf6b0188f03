#pragma once
/// @file Feasibility prediction before motion: what the table must do to play a reference,
/// from the identified model (force IF, with the rigid-mass model below the band the
/// identification resolves) and the identified hydraulic parameters, against the table's
/// limits. The drive Aw dP/dt = IF x a_ref (Section 3.3) gives the pressure force by
/// integration; the chamber pressures follow from it (P1 + P2 = Ps + PR for a matched,
/// critically lapped valve); the flows from continuity (Eqs 4-5); the spool from Eq 19 at that
/// state; the servovalve command from Eq 20. Off-line (allocates, runs FFTs).
#include <string>
#include <vector>

#include "engine/control/controller_config.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::jobs {

/// One predicted peak against its limit; margin = 1 - peak / limit (negative: infeasible). The
/// flow's limit varies with the pressure drop: where it is zero while flow is needed the margin
/// is -infinity and `reason` says why.
struct PredictedQuantity {
  std::string name;  ///< displacement, velocity, flow, force, valve_command, pressure_high, ...
  std::string unit;
  double peak = 0.0;
  double limit = 0.0;   ///< at the worst instant (the flow's: the valve's capacity then)
  double margin = 0.0;  ///< -inf when the limit at the worst instant is zero
  double at_s = 0.0;    ///< when the peak (or the worst ratio) occurs
  std::string reason;   ///< why the margin is not finite ("" when it is)
};

struct PredictionLimits {
  /// The run's interlocks: stroke, velocity and chamber pressure limits are predicted against.
  rt::InterlockLimits interlocks;
  /// Sensor noise of the accelerometer (m/s^2 rms per sample): what the TVC feeds back and
  /// the table then follows within the loop's bandwidth (0 = not counted).
  double accel_noise_rms_m_s2 = 0.0;
};

struct Prediction {
  std::vector<PredictedQuantity> quantities;
  bool feasible = false;
  std::string limiting;  ///< the quantity with the smallest margin
  /// Largest level (dB relative to the level predicted) at which every margin is >= 0; 12 dB
  /// is the search's ceiling, -40 its floor (then feasible is false at any level searched).
  double max_feasible_level_db = 0.0;
  /// Expected rms of a_ref - a_true: the random error of the identified IF (Bendat's
  /// sqrt((1 - g^2)/(2 n g^2)) per line, n blocks; the low-frequency model's fit error below
  /// 1 Hz) through the TVC's sensitivity 1/(1 + L), plus the accelerometer noise the loop
  /// passes on (|L/(1+L)|^2 times its density, to the control rate's Nyquist frequency). L is
  /// the identified loop gain up to 0.8 of the identification band's top and the rigid
  /// table's mass line above. Against noisy simulated runs of El Centro: within 5 % at the
  /// default gains (1, 0.5, 0.25), within 30 % at (2, 1, 0.05), where an unmodelled 1-10 Hz
  /// residual of FL (~0.5 % of the rms) weighs more (tests/engine/jobs/test_prediction_sim).
  double tracking_error_rms_m_s2 = 0.0;
  double tracking_error_rel = 0.0;  ///< over rms(a_ref)
};

/// Predicts the run of `a_ref_m_s2` (level already applied, at known.dt_s, starting and
/// ending at rest) with an fl_tvc controller of the given gains. Throws std::invalid_argument
/// on an empty reference or an identification without a force response.
[[nodiscard]] Prediction predict_run(const std::vector<double>& a_ref_m_s2,
                                     const sysid::IdentificationResult& ident,
                                     const KnownPlant& known, const PredictionLimits& limits,
                                     const control::TvcGains& gains);

}  // namespace shakelab::jobs

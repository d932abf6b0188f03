#pragma once
/// @file Hydraulic parameter identification (paper Section 3.2.2): least squares on the rows of
/// the linearised servoactuator model, Eq 23 (signs as in docs/model.md):
///   row 1:  x''  = -Cp/mp x' + Aw/mp dP + Fp/mp            -> mp, Aw, Cp
///   row 2:  dP'  = -2 Aw beta/v0 x' + 2 g beta sqrt((Ps-PR)/2)/v0 y   -> beta (v0 known), g
///   row 3:  y'   = -y/tau + C_sp/tau u                      -> tau, C_sp
/// with dP = P1 - P2 and Fp the load cell (Eq 22).
///
/// Discretisation: every row is written at the half step t_{n+1/2} between two samples:
/// derivatives are (s_{n+1} - s_n)/dt, levels are (s_n + s_{n+1})/2, and the command is u_n,
/// which is what is held over [t_n, t_{n+1}]. This is the (u_n + u_{n-1})/2 trick of model.md
/// shifted by half a step: it removes the half-step phase error of regressing on u_n at t_n
/// (about 2 % on C_sp and tau); the remaining error of the trapezoidal relation is
/// (dt/tau)^2/12 ~ 1e-5.
///
/// Noise: optionally all signals are low-passed with the same zero-phase filter (FFT brick wall
/// at lowpass_hz, per block, after removing the end-to-end line of the block) before
/// differencing. A linear relation between signals survives any common LTI filter, while the
/// noise on the differentiated regressors (velocity from displacement above all) drops with the
/// bandwidth; lowpass_hz trades that errors-in-variables bias against excitation kept.
/// edge_s of each block is left out of the regression (filter edge effects). With filtering,
/// rows 2 and 3 are solved by instrumental variables (see HydraulicLsOptions).
/// The velocity x' is estimated (VelocityEstimate), since no sensor measures it.
#include "engine/plant/plant_params.hpp"
#include "engine/sysid/identification_record.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::sysid {

/// How the rod velocity (no sensor measures it) is estimated from the record.
enum class VelocityEstimate {
  kDifference,     ///< (x_{n+1} - x_n)/dt: exact to O(dt^2) noise-free, hopeless with noise
  kComplementary,  ///< displacement below the crossover, integrated acceleration above it
};

struct HydraulicLsOptions {
  double lowpass_hz = 0.0;  ///< 0: no filtering (noise-free records); e.g. 50 with noise
  double edge_s = 0.05;     ///< left out at each block end when filtering
  VelocityEstimate velocity = VelocityEstimate::kComplementary;
  double velocity_crossover_hz = 2.0;
  /// With filtering on: passes of instrumental variables for rows 2 and 3, the instrument
  /// for the spool being its noise-free response to the command under the previous pass's
  /// (tau, C_sp). Measured spool noise and the servovalve input noise (process noise, which
  /// the spool regressor responds to) bias plain least squares; the instrument is
  /// uncorrelated with both. 0 = plain least squares.
  int instrumental_passes = 2;
  /// When lowpass_hz == 0 and the unfiltered fit's worst relative residual exceeds
  /// auto_residual_threshold (a noise-free record fits to ~1e-3, a noisy one to ~1), the fit is
  /// redone with lowpass_hz = auto_lowpass_hz. 0 disables this.
  double auto_lowpass_hz = 50.0;
  double auto_residual_threshold = 0.05;
};

/// Least squares of the three rows on the record. `known` supplies v0, Ps, PR only.
/// Throws std::invalid_argument for an empty/inconsistent record or a singular regression.
[[nodiscard]] HydraulicEstimate identify_hydraulics(const IdentificationRecord& rec,
                                                    const plant::PlantParams& known,
                                                    const HydraulicLsOptions& opt = {});

/// Table 2 compares the flow gain per unit of *normalised* spool stroke: g * C_sp * 10 V
/// (= 3.5635e-6 for the model), since the paper's spool is in % of the 1.8 mm full stroke.
[[nodiscard]] inline double normalised_flow_gain(double flow_gain, double full_stroke_m = 1.8e-3) {
  return flow_gain * full_stroke_m;
}

}  // namespace shakelab::sysid

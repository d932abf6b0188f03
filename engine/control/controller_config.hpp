#pragma once
/// @file How a run is controlled (paper Sections 3.3, 3.4, 4.2). SI units.
#include <vector>

namespace shakelab::control {

enum class ControllerKind {
  kFlTvc,      ///< feedback linearization + drive from the IF + parallel TVC (Eq 24)
  kFl,         ///< feedback linearization + drive, no TVC
  kClassical,  ///< voltage drive from the voltage IF, iterated (Section 4.2)
  kOpenLoop,   ///< plays a servovalve voltage record as is
};

/// Which variant of the method: the paper's own discretisation, or ShakeLab's improved one.
enum class Variant { kPaper, kImproved };

/// TVC gains read as SI (Eq 24): V/m, V/(m/s), V/(m/s^2).
struct TvcGains {
  double kd = 1.0;
  double kv = 0.5;
  double ka = 0.25;
};

/// How the improved variant prepares the identified force IF before the drive calculation
/// (Section 3.3; control/response_shaping.hpp). Off-line parameters, SI units.
struct IfShaping {
  /// Time advance of the drive in control periods, as exp(+j w advance dt) on the IF. The FL
  /// law of Eq 19 can only act on the force derivative from the next step on (the command is
  /// held over the step and the spool reaches its target at the step's end), so the drive is
  /// asked for one step ahead of the instant it is read.
  double advance_samples = 1.0;
  /// Frequency smoothing of the IF above smoothing_from_hz, over +/- smoothing_rel_halfwidth * f
  /// (constant relative bandwidth). Above the building's modes the IF is smooth (mass line
  /// plus the tails of the modes), while a noisy identification scatters from bin to bin
  /// (SNR-limited at 40-80 Hz); averaging M bins divides the scatter by about sqrt(M).
  /// 0 disables.
  double smoothing_rel_halfwidth = 0.03;
  double smoothing_from_hz = 20.0;  ///< fully smoothed above 1.25x this, plain below 0.75x
  /// Weight of each bin in the average: uniform, or its inverse variance from the coherence,
  /// gamma^2 / (1 - gamma^2) (Bendat & Piersol: var|H|/|H|^2 ~ (1 - gamma^2)/(2 n gamma^2)).
  /// Off by default: measured on the paper reference with noise (seeds 1-2), it changed the
  /// error by +0.5 % (0.01504 against 0.01493 m/s^2): above 20 Hz the coherence is nearly
  /// uniform within a +/-3 % window, so the weights are too.
  bool coherence_weighted = false;
  /// 0: (weighted) moving average; 2: (weighted) local quadratic fit, which keeps the IF's
  /// curvature over the window instead of flattening it (no bias on a parabola). 0 by default:
  /// the parabola's larger variance cost more than its smaller bias (0.0157 against 0.0149
  /// m/s^2 at 40-80 Hz dominated, same runs as above).
  int fit_order = 0;
  /// Eq 19's F2 = -beta Aw^2 v (1/V1 + 1/V2) cancels the oil column's reaction to the piston's
  /// velocity. true: with the reference velocity (the motion the drive was computed for), so
  /// any deviation v - v_ref is left to the oil column, which then acts as a spring of
  /// stiffness 2 beta Aw^2/v0 (24 Hz with the moving mass) pulling the table back onto the
  /// reference: feedback from the physics, with no sensor noise in it. false: with the
  /// velocity estimate (complementary filter of x and a), as the paper writes Eq 19, which
  /// cancels that spring and leaves the table a free mass under the FL law.
  /// (Not an IF parameter: an improved-variant choice of the FL law, kept with the others.)
  bool f2_reference_velocity = true;
};

struct ControllerConfig {
  ControllerKind kind = ControllerKind::kFlTvc;
  Variant variant = Variant::kPaper;
  TvcGains tvc;
  int classical_iterations = 1;        ///< runs of the classical method (1 = initial drive only)
  double classical_gain = 0.5;         ///< k in d(n+1) = d(n) + k IF (aref - a(n))
  double velocity_crossover_hz = 2.0;  ///< complementary filter of x and a for the velocity
  IfShaping if_shaping;                ///< Variant::kImproved only
};

}  // namespace shakelab::control

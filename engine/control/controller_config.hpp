#pragma once
/// @file How a run is controlled (paper Sections 3.3, 3.4, 4.2). SI units.
#include <vector>

namespace shakelab::control {

enum class ControllerKind {
  kFlTvc,     ///< feedback linearization + drive from the IF + parallel TVC (Eq 24)
  kFl,        ///< feedback linearization + drive, no TVC
  kClassical, ///< voltage drive from the voltage IF, iterated (Section 4.2)
  kOpenLoop,  ///< plays a servovalve voltage record as is
};

/// Which variant of the method: the paper's own discretisation, or ShakeLab's improved one.
enum class Variant { kPaper, kImproved };

/// TVC gains read as SI (Eq 24): V/m, V/(m/s), V/(m/s^2).
struct TvcGains {
  double kd = 1.0;
  double kv = 0.5;
  double ka = 0.25;
};

struct ControllerConfig {
  ControllerKind kind = ControllerKind::kFlTvc;
  Variant variant = Variant::kPaper;
  TvcGains tvc;
  int classical_iterations = 1;   ///< runs of the classical method (1 = initial drive only)
  double classical_gain = 0.5;    ///< k in d(n+1) = d(n) + k IF (aref - a(n))
  double velocity_crossover_hz = 2.0; ///< complementary filter of x and a for the velocity
};

}  // namespace shakelab::control

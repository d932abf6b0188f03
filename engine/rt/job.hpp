#pragma once
/// @file A job the real-time loop executes: an identification block sequence or a run,
/// prepared entirely off the loop (controller built, setpoints computed, recording buffers
/// allocated) and handed to the loop by pointer. The loop writes the recording and the
/// outcome; the owner reads them after the job comes back through the return ring.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "engine/control/cycle_controller.hpp"
#include "engine/control/setpoint.hpp"
#include "engine/io/plant.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/pacing.hpp"

namespace shakelab::rt {

enum class JobKind : std::uint8_t { kIdentification, kRun };

/// Outcome. kPending until the loop has run it; kRefused when the loop would not start it
/// (busy, in fault, or fast pacing asked of a hardware plant).
enum class JobStatus : std::uint8_t { kPending, kCompleted, kAborted, kFailed, kRefused };
[[nodiscard]] const char* to_string(JobKind k) noexcept;
[[nodiscard]] const char* to_string(JobStatus s) noexcept;

/// Linear amplitude factor of a level in dB (0 dB = 1, -6 dB ~ 0.501, +6 dB ~ 1.995).
[[nodiscard]] double level_db_to_scale(double level_db);

/// How the table is brought to rest after a trip or an abort.
/// Sequence: (1) abort fade: the setpoint is multiplied by 0.5*(1 + cos(pi*t/abort_fade_s))
/// while the job's controller keeps tracking it (a TVC pulls the table back to centre); for
/// jobs without a displacement loop (open loop, classical, identification, FL without TVC)
/// the centering PD below is added to the controller's output from the start of the fade.
/// The acceleration term is what keeps it stable: the oil column (24 Hz with the whole
/// moving mass) is nearly undamped at a closed valve, and a pure PD on x and v through the
/// valve's integrating flow puts its pole pair in the right half plane (Re +7.8 1/s for
/// kp = 20, kv = 1 on the Table 1 plant); ka = 0.1 V/(m/s^2) moves it to Re -31 1/s and
/// leaves the centering pole at -4.1 1/s.
/// (2) centering: the PD alone, u = -kp*x - kv*v - ka*a on measured x, estimated v and
/// measured a, until the
/// table is at rest (|x| < rest_displacement_m and |v| < rest_velocity_m_s for rest_hold_s) or
/// centering_timeout_s. A sensor or io trip trusts neither x nor the estimated velocity: the last
/// sane command is ramped to 0 V with the same cosine over sensor_null_ramp_s (a critically
/// lapped valve at null blocks both ports and the table stops where it is; the ramp is long
/// against the 41 ms oil-column period so as not to ring it) with only the acceleration term
/// -ka*a added while a is sane (then for a tail as long again with the damping alone), a
/// last cycle writes exactly 0 V, and the job ends there. A non-finite controller output is
/// handled as a sensor trip on the valve-command channel.
struct SettleParams {
  double kp_v_m = 20.0;    ///< V/m: about 0.22 s time constant with 0.226 (m/s)/V
  double kv_v_m_s = 1.0;   ///< V/(m/s)
  double ka_v_m_s2 = 0.1;  ///< V/(m/s^2), damps the oil column
  double rest_displacement_m = 2e-3;
  double rest_velocity_m_s = 5e-3;
  double rest_hold_s = 0.1;
  double centering_timeout_s = 5.0;
  double sensor_null_ramp_s = 0.1;
  void validate() const;  ///< throws std::invalid_argument on non-finite or negative values
};

/// Time histories written by the loop, one element per cycle executed (tracking and settle
/// phases alike), preallocated by Job::prepare(). `samples` tells how many are valid; the
/// owner calls trim() off the loop to drop the unused tail.
struct Recording {
  std::vector<double> t;     ///< s, plant time of the sample
  std::vector<double> aref;  ///< m/s^2, reference actually given (scaled, enveloped, faded)
  std::vector<double> a;     ///< m/s^2, measured
  std::vector<double> err;   ///< m/s^2, aref - a
  std::vector<double> x;     ///< m, measured displacement
  /// N/s, pressure-force derivative Aw*d(P1-P2)/dt from the measured pressures by a backward
  /// difference over one step (0 on the first sample); Aw = Job::piston_area_m2.
  std::vector<double> dp;
  std::vector<double> ysp;  ///< m, measured spool position
  std::vector<double> u;    ///< V, servovalve command written (clamped to the valve limit)
  // aref, err and dp are kept for runs only (empty for identifications, which have no
  // reference); the telemetry carries them either way.
  // Identification records only (empty for runs): what the post-processing needs besides u.
  std::vector<double> p1;         ///< Pa
  std::vector<double> p2;         ///< Pa
  std::vector<double> load_cell;  ///< N
  std::size_t samples = 0;

  void trim();  ///< shrinks every signal to `samples`. Not RT-safe.
};

/// Why and when a job was stopped.
struct AbortInfo {
  Trip trip;                  ///< reason (kOperator for an abort command) and numbers
  double t_s = 0.0;           ///< plant time of the trip
  std::size_t at_sample = 0;  ///< setpoint index at the trip
  bool settled = false;       ///< the table came to rest before centering_timeout_s
  double settled_t_s = 0.0;   ///< plant time at which the settle phase ended
};

struct Job {
  JobKind kind = JobKind::kRun;
  std::uint64_t id = 0;  ///< the archive's id; 0 is reserved for "no job"
  std::unique_ptr<control::CycleController> controller;
  /// One setpoint per cycle, unscaled; the loop applies level_scale and the fade envelope.
  std::vector<control::Setpoint> setpoints;
  double level_scale = 1.0;  ///< multiplies the whole setpoint (see level_db_to_scale)
  double fade_in_s = 0.0;    ///< cosine taper 0.5*(1 - cos(pi*t/fade_in_s)) at the start
  double fade_out_s = 0.0;   ///< mirror taper ending at 0 on the last setpoint
  /// True when the controller closes a displacement loop (FL+TVC): the abort fade then
  /// relies on it; otherwise the centering PD acts from the start of the fade.
  bool has_tvc = false;
  double piston_area_m2 = 5.9e-3;  ///< Aw for the recorded dp signal
  InterlockLimits limits;
  SettleParams settle;
  double velocity_crossover_hz = 2.0;  ///< the loop's own velocity estimator
  std::optional<Pacing> pacing;        ///< per-job override of the loop's pacing
  /// Runs on the loop thread before the first cycle and outside the timed cycles (e.g. reset
  /// and reseed a SimulatedPlant). May be non-RT; must not throw.
  std::function<void(io::Plant&)> on_start;

  Recording recording;

  // Written by the loop.
  JobStatus status = JobStatus::kPending;
  AbortInfo abort;
  std::size_t samples_executed = 0;  ///< setpoints consumed
  std::size_t cycles_executed = 0;   ///< all cycles, settle phases included

  /// Validates the job and allocates the recording for setpoints.size() cycles plus the
  /// longest settle path. Throws std::invalid_argument naming the offending values. Not
  /// RT-safe: call before handing the job over.
  void prepare(double dt_s, double end_stop_m);
  /// Upper bound of the cycles this job can take (tracking + abort fade + centering).
  [[nodiscard]] std::size_t max_cycles(double dt_s) const;
  /// Scale x fade envelope at setpoint index n (0 outside the sequence). RT-safe.
  [[nodiscard]] double envelope(std::size_t n, double dt_s) const noexcept;
};

}  // namespace shakelab::rt

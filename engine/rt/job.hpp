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
#include "engine/rt/stop_controller.hpp"
#include "engine/rt/stop_planner.hpp"

namespace shakelab::rt {

enum class JobKind : std::uint8_t { kIdentification, kRun };

/// Outcome. kPending until the loop has run it; kRefused when the loop would not start it
/// (busy, in fault, or fast pacing asked of a hardware plant).
enum class JobStatus : std::uint8_t { kPending, kCompleted, kAborted, kFailed, kRefused };
[[nodiscard]] const char* to_string(JobKind k) noexcept;
[[nodiscard]] const char* to_string(JobStatus s) noexcept;

/// Linear amplitude factor of a level in dB (0 dB = 1, -6 dB ~ 0.501, +6 dB ~ 1.995).
[[nodiscard]] double level_db_to_scale(double level_db);

/// Whole cycles that `seconds` takes at dt_s, at least 1 (the phases of a stop). RT-safe.
[[nodiscard]] std::size_t cycles_of(double seconds, double dt_s) noexcept;

/// The abort fade's cosine taper, 1 -> 0 over n cycles: 0.5 (1 + cos(pi k / n)), 0 from k = n.
[[nodiscard]] double taper_down(std::size_t k, std::size_t n) noexcept;

/// How a stop after a trip or an abort is tracked and ended (issue 12; the planner is
/// rt::plan_stop, the laws rt::StopGains). Sequence:
/// (1) stopping: from the state at the trip, the planned jerk-limited deceleration to rest,
///     and for jobs whose drive carries a reference motion and whose controller is still
///     trusted, the reference faded out over InterlockLimits::abort_fade_s on top of it;
/// (2) centering: a planned rest-to-rest move back to x = 0 (peak velocity, acceleration and
///     jerk below), then held until at rest (|x| < rest_displacement_m and x moving less than
///     rest_velocity_m_s over rest_hold_s) or until centering_timeout_s after (2) began;
/// (3) when the displacement cannot be trusted (a failed x sensor) there is no centering:
///     after the stop the valve command is ramped to null over sensor_null_ramp_s (a
///     critically lapped valve at null blocks both ports: the table is held where it is), and
///     a last cycle writes exactly 0 V.
struct StopParams {
  StopGains gains;
  double centering_velocity_m_s = 0.1;
  double centering_accel_m_s2 = 0.5;
  double centering_jerk_m_s3 = 50.0;
  double rest_displacement_m = 2e-3;
  double rest_velocity_m_s = 5e-3;
  double rest_hold_s = 0.1;
  double centering_timeout_s = 5.0;
  double sensor_null_ramp_s = 0.1;
  /// Longest stop phase the recording is sized for; a longer plan (|v| of metres per second)
  /// is cut there and centering starts.
  double max_stop_s = 2.0;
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
  /// m/s^2, the simulator's true table acceleration at the sample (io::SimulationTruth); empty
  /// when the plant offers none (hardware). Never seen by a controller.
  std::vector<double> a_true;
  // aref, err and dp are kept for runs only (empty for identifications, which have no
  // reference); the telemetry carries them either way.
  // Identification records only (empty for runs): what the post-processing needs besides u.
  std::vector<double> p1;         ///< Pa
  std::vector<double> p2;         ///< Pa
  std::vector<double> load_cell;  ///< N
  std::size_t samples = 0;

  void trim();  ///< shrinks every signal to `samples`. Not RT-safe.
};

/// What a stop may trust after its trip (decided in the trip's cycle).
enum class StopMode : std::uint8_t {
  kWithReference,   ///< controller kept: the reference fades while the stop acts through it
  kDriveCut,        ///< drive and controller dropped; x, v, a trusted (valve law)
  kNoAcceleration,  ///< a failed: pressures stand in for it (a = Aw (P1 - P2) / M)
  kNoPosition,      ///< x failed: velocity from a alone, no position loop, then null
  kNull,            ///< nothing left to close a loop on (x and a lost, the I/O link lost):
                    ///< the valve ramped to null from where its spool is
};
[[nodiscard]] const char* to_string(StopMode m) noexcept;

/// Why and when a job was stopped, and how.
struct AbortInfo {
  Trip trip;                  ///< reason (kOperator for an abort command) and numbers
  double t_s = 0.0;           ///< plant time of the trip
  std::size_t at_sample = 0;  ///< setpoint index at the trip
  bool settled = false;       ///< the table came to rest before centering_timeout_s
  double settled_t_s = 0.0;   ///< plant time at which the settle phase ended
  StopMode mode = StopMode::kDriveCut;
  StopActuation actuation = StopActuation::kValve;
  StopFit fit =
      StopFit::kPreferred;          ///< how the plan fitted the stroke (above_limit(): it says so)
  double planned_decel_m_s2 = 0.0;  ///< peak |a| of the planned stop
  double planned_duration_s = 0.0;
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
  /// The setpoints' d_ref and v_ref describe the motion the drive produces (FL jobs; classical
  /// jobs, whose drive plays a_ref): a stop then fades that reference while it stops the drift
  /// around it. False (open loop, identification): a stop cuts the drive.
  bool has_reference_motion = false;
  /// kForceRate: the controller is FL, and a stop acts through the setpoint's dp_des.
  StopActuation stop_actuation = StopActuation::kValve;
  StopModel stop_model;
  double piston_area_m2 = 5.9e-3;  ///< Aw for the recorded dp signal
  InterlockLimits limits;
  StopParams stop;
  double end_stop_m = 0.1502;  ///< +/- v0/Aw, set by prepare(): a stop's hard bound
  /// Crossover of the cycle's one velocity estimate (shared by controller, interlocks, stop).
  double velocity_crossover_hz = 2.0;
  std::optional<Pacing> pacing;  ///< per-job override of the loop's pacing
  /// Runs on the loop thread before the first cycle and outside the timed cycles (e.g. reset
  /// and reseed a SimulatedPlant). May be non-RT; must not throw.
  std::function<void(io::Plant&)> on_start;

  Recording recording;
  /// min and max of d_ref over blocks of kEnvelopeBlock setpoints (prepare()): what a faded
  /// reference can still add to the table's excursion during a stop.
  static constexpr std::size_t kEnvelopeBlock = 256;
  std::vector<double> d_ref_block_min;
  std::vector<double> d_ref_block_max;
  /// min(0, d_ref) and max(0, d_ref) over all setpoints (prepare()), unscaled.
  double d_ref_min_m = 0.0;
  double d_ref_max_m = 0.0;
  /// taper_down(k, fade_cycles) for k < fade_cycles = cycles_of(limits.abort_fade_s, dt_s)
  /// (prepare(), up to kFadeTableMax entries): the same values, looked up in the cycle.
  static constexpr std::size_t kFadeTableMax = std::size_t{1} << 16;
  std::vector<double> fade_table;

  // Written by the loop.
  JobStatus status = JobStatus::kPending;
  AbortInfo abort;
  std::size_t samples_executed = 0;  ///< setpoints consumed
  std::size_t cycles_executed = 0;   ///< all cycles, settle phases included

  /// Validates the job and allocates the recording for setpoints.size() cycles plus the
  /// longest stop path. Throws std::invalid_argument naming the offending values. Not
  /// RT-safe: call before handing the job over.
  void prepare(double dt_s, double end_stop_m);
  /// Upper bound of the cycles this job can take (tracking + stop + centering + null ramp).
  [[nodiscard]] std::size_t max_cycles(double dt_s) const;
  /// Scale x fade envelope at setpoint index n (0 outside the sequence). RT-safe.
  [[nodiscard]] double envelope(std::size_t n, double dt_s) const noexcept {
    if (fade_in_s == 0.0 && fade_out_s == 0.0) return n < setpoints.size() ? level_scale : 0.0;
    return faded_envelope(n, dt_s);
  }
  /// Range of the reference's displacement faded from setpoint n over `count` cycles,
  /// g(k) level_scale d_ref(n + k) with g the abort fade's cosine (0 included: it ends at 0),
  /// bounded from the block envelopes: a little wider than exact, and at most ~20 blocks of
  /// work for a 0.5 s fade. RT-safe.
  void reference_excursion(std::size_t n, std::size_t count, double& lo_m,
                           double& hi_m) const noexcept;

 private:
  [[nodiscard]] double faded_envelope(std::size_t n, double dt_s) const noexcept;

 public:
  /// Bounds of reference_excursion() for any n and count: level_scale times min(0, d_ref) and
  /// max(0, d_ref) over the whole drive. lo_m <= every excursion's lo and hi_m >= every
  /// excursion's hi, in floating point too (the fade is in [0, 1] and rounding is monotone).
  void reference_reach(double& lo_m, double& hi_m) const noexcept {
    const double k = level_scale < 0.0 ? -level_scale : level_scale;
    lo_m = k * d_ref_min_m;
    hi_m = k * d_ref_max_m;
  }
  /// taper_down(k, count), from fade_table when count is the one it was made for. RT-safe.
  [[nodiscard]] double fade_gain(std::size_t k, std::size_t count) const noexcept {
    if (count != fade_table.size()) return taper_down(k, count);
    return k < count ? fade_table[k] : 0.0;
  }
};

}  // namespace shakelab::rt

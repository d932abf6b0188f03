#pragma once
/// @file The cycle: the one piece of code that executes a Job, shared by the loop thread
/// (rt::Loop) and the caller-thread path (rt::run_blocking). Per cycle:
///   plant.read() -> one velocity estimate -> phase (track | stop | centre | null) ->
///   plant.write() -> record -> telemetry -> plant.advance().
/// The phases are small functions; a trip or an abort in any of them hands over to the
/// planned stop (rt::plan_stop, rt::StopGains). Everything here is noexcept and
/// allocation-free; the job and the checker's window are prepared before begin().
#include <cstddef>

#include "engine/control/complementary_filter.hpp"
#include "engine/io/plant.hpp"
#include "engine/io/simulation_truth.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/motion_profile.hpp"
#include "engine/rt/telemetry.hpp"

namespace shakelab::rt {

/// What one cycle did, for the loop's state machine and events.
struct CycleReport {
  bool finished = false;     ///< the job is over (status set); hand it back
  bool tripped_now = false;  ///< an interlock or abort fired in this cycle (see job.abort)
  CyclePhase phase = CyclePhase::kIdle;
};

/// How the loop holds the table between jobs (realtime pacing): the stop's valve law towards
/// rest at centre.
struct IdleHold {
  StopGains gains;
  StopModel model;
  double valve_limit_v = 10.0;  ///< the plant's servovalve input limit
  double velocity_crossover_hz = 2.0;
};

class JobRunner {
 public:
  /// Preallocates the interlock checker's RMS window (samples). Not RT-safe.
  explicit JobRunner(std::size_t max_rms_window_samples = 100000);

  /// Binds a prepared job to `plant`: resets its controller, the estimator and the checker,
  /// and looks up the plant's io::SimulationTruth (a_true, frozen-check exemption). False (job
  /// marked kFailed, nothing bound) when the job was not prepared for the plant's dt or its
  /// RMS window exceeds the preallocated one. RT-safe.
  bool begin(Job& job, const io::Plant& plant) noexcept;
  /// Runs one cycle of the bound job. RT-safe.
  CycleReport step(io::Plant& plant, int overrun_streak, const TelemetryOut& out) noexcept;
  /// One cycle without a job (realtime idle): holds the table at rest at centre when `hold`,
  /// else the valve at null (0 V). RT-safe.
  void idle_step(io::Plant& plant, const IdleHold& idle, bool hold,
                 const TelemetryOut& out) noexcept;

  /// Operator abort of the bound job: takes the planned stop on the next cycle. RT-safe.
  void request_abort() noexcept { abort_requested_ = true; }

  [[nodiscard]] Job* job() const noexcept { return job_; }
  void release() noexcept { job_ = nullptr; }
  [[nodiscard]] CyclePhase phase() const noexcept { return phase_; }
  /// Fraction of the setpoints consumed, 0..1.
  [[nodiscard]] double progress() const noexcept;
  [[nodiscard]] double rms_error_m_s2() const noexcept { return checker_.rms_error_m_s2(); }

 private:
  /// One cycle's inputs: measurements, what can be trusted of them, the velocity estimate.
  struct Sense {
    const io::Measurements& m;  ///< the cycle's reading, held by step()
    StopFeedback fb;            ///< x, v, a (or substitutes) for the stop laws
    Trip failed;                ///< a non-finite reading this cycle (kSensor), else kNone
  };
  Sense sense(const io::Measurements& m) noexcept;
  [[nodiscard]] double track(const Sense& s, int overrun_streak, CycleReport& report,
                             double& aref) noexcept;
  void begin_stop(const Trip& trip, Sense& s, const control::Setpoint& sp) noexcept;
  [[nodiscard]] double stop(const Sense& s, double& aref) noexcept;
  [[nodiscard]] double centre(const Sense& s, double& aref) noexcept;
  [[nodiscard]] double null_valve(const Sense& s) noexcept;
  void plan_null(const Sense& s) noexcept;  // sizes the null ramp (and says how it fitted)
  [[nodiscard]] double null_start_command() const noexcept;
  /// The stop's command towards `target` (plan `ff` + faded reference `ref`), through the
  /// job's controller (kWithReference) or the valve law.
  [[nodiscard]] double stop_command(const Sense& s, const MotionPoint& ff,
                                    const control::Setpoint& ref) noexcept;
  void start_centering(const Sense& s) noexcept;
  [[nodiscard]] bool at_rest(const Sense& s) noexcept;
  void record_and_publish(const Sense& s, double aref, double u, const TelemetryOut& out) noexcept;

  InterlockChecker checker_;
  /// The cycle's one velocity estimate: the FL controller's complementary filter, so that the
  /// controller, the interlocks and the stop all see the same number.
  control::ComplementaryVelocityFilter velocity_;
  const io::SimulationTruth* truth_ = nullptr;
  Job* job_ = nullptr;
  double dt_s_ = 1e-4;
  CyclePhase phase_ = CyclePhase::kIdle;
  bool abort_requested_ = false;
  bool idle_ready_ = false;  // the estimate is set up for idle cycles
  bool primed_ = false;      // the estimate has started from the table's position

  // The stop (valid from a trip to the end of the job).
  StopPlan plan_{};
  MotionProfile centering_{};
  std::size_t phase_cycles_ = 0;  // cycles spent in the current phase
  std::size_t fade_cycles_ = 1;
  std::size_t fade_index_ = 0;  // setpoint index followed while the reference fades
  std::size_t null_cycles_ = 1;
  std::size_t stop_cycles_ = 1;  // length of the stopping phase
  std::size_t rest_cycles_ = 0;
  double rest_x_lo_ = 0.0, rest_x_hi_ = 0.0;  // x over the current rest window
  double null_from_v_ = 0.0;
  double last_u_ = 0.0;
  // Where the spool is, as the command that would hold it there: the commands written,
  // through the spool's first-order lag (Eq 1). What a null stop ramps from.
  double spool_v_ = 0.0;
  double spool_decay_ = 0.0;
  // The drift at the trip (x - d_ref, v - v_ref): the kept controller's references carry it
  // and let it go over the fade, so that its own loops see no step at the trip.
  double drift_x_ = 0.0, drift_v_ = 0.0;
  std::size_t since_trip_ = 0;

  // Frozen-x anchor: the estimate when x last changed, and a alone integrated since, so a
  // frozen-x trip starts its stop from a velocity the frozen readings did not drag down.
  double anchor_x_ = 0.0, anchor_v_ = 0.0, anchor_dv_ = 0.0, anchor_dx_ = 0.0;
  double last_x_ = 0.0;

  double last_dpress_pa_ = 0.0;
  bool have_last_dpress_ = false;
  double dp_n_s_ = 0.0;
};

}  // namespace shakelab::rt

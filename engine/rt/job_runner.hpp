#pragma once
/// @file The cycle: the one piece of code that executes a Job, shared by the loop thread
/// (rt::Loop) and the caller-thread path (rt::run_blocking). Per cycle:
///   plant.read() -> controller.update() -> interlocks -> plant.write() -> record ->
///   telemetry -> plant.advance().
/// Everything here is noexcept and allocation-free; the job and the checker's window are
/// prepared before begin().
#include <cstddef>

#include "engine/io/plant.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/telemetry.hpp"
#include "engine/rt/velocity_estimator.hpp"

namespace shakelab::rt {

/// What one cycle did, for the loop's state machine and events.
struct CycleReport {
  bool finished = false;     ///< the job is over (status set); hand it back
  bool tripped_now = false;  ///< an interlock or abort fired in this cycle (see job.abort)
  CyclePhase phase = CyclePhase::kIdle;
};

class JobRunner {
 public:
  /// Preallocates the interlock checker's RMS window (samples). Not RT-safe.
  explicit JobRunner(std::size_t max_rms_window_samples = 100000);

  /// Binds a prepared job: resets its controller, the estimator and the checker. False
  /// (job marked kFailed, nothing bound) when the job was not prepared for this dt or its RMS
  /// window exceeds the preallocated one. RT-safe.
  bool begin(Job& job, double dt_s) noexcept;
  /// Runs one cycle of the bound job. RT-safe.
  CycleReport step(io::Plant& plant, int overrun_streak, const TelemetryOut& out) noexcept;
  /// One cycle without a job (realtime idle): the centering PD holds the table when
  /// `hold` is true, else the valve is held at null (0 V). RT-safe.
  void idle_step(io::Plant& plant, const SettleParams& settle, bool hold,
                 const TelemetryOut& out) noexcept;

  /// Operator abort of the bound job: takes the safe path on the next cycle. RT-safe.
  void request_abort() noexcept { abort_requested_ = true; }
  void set_tvc_gains(double kd, double kv, double ka) noexcept;

  [[nodiscard]] Job* job() const noexcept { return job_; }
  void release() noexcept { job_ = nullptr; }
  [[nodiscard]] CyclePhase phase() const noexcept { return phase_; }
  /// Fraction of the setpoints consumed, 0..1.
  [[nodiscard]] double progress() const noexcept;
  [[nodiscard]] double rms_error_m_s2() const noexcept { return checker_.rms_error_m_s2(); }

 private:
  double centering_pd(const io::Measurements& m, double v, const SettleParams& s) const noexcept;
  void enter_abort(const Trip& trip, const io::Measurements& m) noexcept;
  void record_and_publish(const io::Measurements& m, double aref, double u,
                          const TelemetryOut& out) noexcept;

  InterlockChecker checker_;
  VelocityEstimator velocity_;
  Job* job_ = nullptr;
  double dt_s_ = 1e-4;
  CyclePhase phase_ = CyclePhase::kIdle;
  bool abort_requested_ = false;
  std::size_t fade_index_ = 0;    // setpoint index followed during the abort fade
  std::size_t phase_cycles_ = 0;  // cycles spent in the current settle phase
  std::size_t fade_cycles_ = 1;
  std::size_t null_cycles_ = 1;
  std::size_t rest_cycles_ = 0;
  double last_u_ = 0.0;
  double null_from_v_ = 0.0;
  double last_dpress_pa_ = 0.0;
  bool have_last_dpress_ = false;
  double dp_n_s_ = 0.0;
  double v_m_s_ = 0.0;
};

}  // namespace shakelab::rt

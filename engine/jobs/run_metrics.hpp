#pragma once
/// @file Figures of a finished job's recording: the tracked part (the test's own figures), the
/// whole record, and the stop that ended it early (issue 12). Off the loop (allocates, FFTs).
/// SI units.
#include <optional>
#include <string>
#include <vector>

#include "engine/rt/job.hpp"

namespace shakelab::jobs {

/// RMS acceleration error in one frequency band.
struct BandError {
  double lo_hz = 0.0;
  double hi_hz = 0.0;
  double rms_m_s2 = 0.0;
};

/// Peaks over every sample recorded, stop and centering included.
struct RecordMetrics {
  double duration_s = 0.0;
  double peak_accel_m_s2 = 0.0;                ///< measured
  std::optional<double> peak_accel_true_m_s2;  ///< the simulator's truth; none on hardware
  double peak_displacement_m = 0.0;
  double peak_velocity_m_s = 0.0;  ///< from the measured acceleration, drift-free integration
  double valve_saturated_s = 0.0;  ///< time the written command sat at the valve limit
};

/// The stop of a job that did not complete, from the trip to the end of the record.
struct StopMetrics {
  rt::Trip trip;           ///< reason, channel, value against limit
  double started_s = 0.0;  ///< plant time of the trip
  double duration_s = 0.0;
  /// Peak |a| over the stop: what the specimen felt, the fading reference included. The
  /// measured figures are NaN when the accelerometer was lost (the true ones stand).
  double peak_accel_m_s2 = 0.0;
  std::optional<double> peak_accel_true_m_s2;
  /// Peak |a - aref| over the stop (aref: the reference as played, faded; zero once the
  /// drive is cut): the acceleration the stop itself added. This is what the stop limit
  /// (interlocks.stop_accel_limit_m_s2) bounds.
  double peak_stop_accel_m_s2 = 0.0;
  std::optional<double> peak_stop_accel_true_m_s2;
  double peak_velocity_m_s = 0.0;
  double final_displacement_m = 0.0;
  double valve_saturated_s = 0.0;
  double planned_decel_m_s2 = 0.0;
  rt::StopFit fit = rt::StopFit::kPreferred;
  rt::StopMode mode = rt::StopMode::kDriveCut;
  bool above_limit = false;  ///< the plan had to exceed the limit: physics left no choice
  bool settled = false;      ///< came to rest (or hydraulically locked) before its timeout
};

/// Figures of a finished run. The first group covers the tracking phase only (what the test
/// achieved while it ran); `record` every sample; `stop` the stop when the run ended early.
struct RunMetrics {
  double accel_error_rms_m_s2 = 0.0;
  double accel_error_peak_m_s2 = 0.0;
  double accel_error_rms_rel = 0.0;  ///< rms(err) / rms(aref)
  /// rms(aref - a_true), the simulator's true table acceleration (none on hardware): tracking
  /// apart from the accelerometer's own noise.
  std::optional<double> accel_error_rms_true_m_s2;
  double peak_displacement_m = 0.0;
  double peak_velocity_m_s = 0.0;  ///< from the measured acceleration (drift-free integration)
  double peak_accel_m_s2 = 0.0;
  double reference_peak_accel_m_s2 = 0.0;
  double duration_s = 0.0;       ///< tracking time executed
  std::vector<BandError> bands;  ///< per-band RMS error (Parseval over the tracking phase)
  // Issue 19: the reference as given by the user against the reference as played
  // (add_given_reference_metrics, engine/jobs/played_reference.hpp). "As given" is the
  // user's own acceleration at the run's level: for a conditioned record (issue 15) the record
  // before its conditioning, on the loop's time grid.
  /// rms(level * a_given - a) over the tracking phase; equals accel_error_rms_m_s2 when the
  /// reference was played as given.
  double accel_error_rms_given_m_s2 = 0.0;
  /// rms(level * a_given - a_true) (the simulator's truth; none on hardware).
  std::optional<double> accel_error_rms_given_true_m_s2;
  /// A conditioned record: rms(level * a_conditioned - a), against the record as the
  /// conditioning the spec asked for made it (before any fade; equal to accel_error_rms_m_s2
  /// when it was played as conditioned, which a rest-to-rest conditioning always is). The RMS
  /// acceptance is judged against this one, not against the unconditioned record, whose
  /// difference the user asked for. None for any other reference.
  std::optional<double> accel_error_rms_conditioned_m_s2;
  /// rms(level * (a_given - a_played)) over the whole reference: what the conditioning and the
  /// fades changed.
  double reference_difference_rms_m_s2 = 0.0;
  bool reference_as_given = true;  ///< played unmodified: not conditioned, not faded
  std::string reference_reason;
  RecordMetrics record;
  std::optional<StopMetrics> stop;
};

/// Metrics of a finished run job. The bands are 0-1, 1-10, 10-40, 40-80, 80-200 Hz.
RunMetrics run_metrics(const rt::Job& job, double dt_s);

/// The whole-record and stop figures alone (also for identification jobs). `stop` is empty
/// for a job that completed.
RecordMetrics record_metrics(const rt::Job& job, double dt_s);
std::optional<StopMetrics> stop_metrics(const rt::Job& job, double dt_s);

}  // namespace shakelab::jobs

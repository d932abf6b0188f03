#pragma once
/// @file What the loop publishes, by value, through its outgoing SPSC rings: one telemetry
/// sample per cycle and an event per state change. Plain, trivially copyable structs.
#include <atomic>
#include <cstdint>

#include "engine/rt/interlocks.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/spsc_ring.hpp"

namespace shakelab::rt {

/// Phase of the cycle that produced a sample.
enum class CyclePhase : std::uint8_t {
  kIdle,        ///< no job (realtime pacing keeps cycling, holding the table)
  kTracking,    ///< following the job's setpoints
  kStopping,    ///< the planned stop after a trip or abort (and the reference's fade)
  kCentering,   ///< the planned move back to centre, then held until at rest
  kSensorNull,  ///< no trusted displacement (or nothing trusted): command ramped to null
  kDone,
};
[[nodiscard]] const char* to_string(CyclePhase p) noexcept;

struct TelemetrySample {
  std::uint64_t job_id = 0;  ///< 0 while idle
  double t_s = 0.0;          ///< plant time
  double aref_m_s2 = 0.0;
  double a_m_s2 = 0.0;
  double err_m_s2 = 0.0;  ///< aref - a
  double x_m = 0.0;
  double dp_n_s = 0.0;        ///< Aw*d(P1-P2)/dt from measured pressures (see Recording::dp)
  double ysp_m = 0.0;         ///< measured spool position
  double u_v = 0.0;           ///< command written
  double rms_err_m_s2 = 0.0;  ///< running RMS error of the interlock's sliding window
  CyclePhase phase = CyclePhase::kIdle;
};

enum class LoopEventType : std::uint8_t {
  kJobStarted,
  kJobFinished,    ///< status completed | aborted | failed
  kInterlockTrip,  ///< reason, value, limit (also kOperator for an abort command)
  kStartRefused,   ///< a start command while busy or in fault; the job comes back kRefused
  kFaultCleared,   ///< reset command accepted
  kResetRefused,   ///< reset while a job is still active
};
[[nodiscard]] const char* to_string(LoopEventType t) noexcept;

struct LoopEvent {
  LoopEventType type = LoopEventType::kJobStarted;
  std::uint64_t job_id = 0;
  double t_s = 0.0;  ///< plant time
  JobStatus status = JobStatus::kPending;
  TripReason reason = TripReason::kNone;
  SensorChannel channel = SensorChannel::kNone;
  double value = 0.0;
  double limit = 0.0;
};

/// Where a cycle sends its sample; null members mean "nowhere" (run_blocking).
struct TelemetryOut {
  SpscRing<TelemetrySample>* ring = nullptr;
  std::atomic<std::uint64_t>* dropped = nullptr;  ///< samples lost to a full ring
};

}  // namespace shakelab::rt

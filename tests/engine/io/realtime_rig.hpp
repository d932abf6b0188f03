#pragma once
// A realtime rig for the link's fault tests: an I/O-unit emulator thread with its fault
// injector (faulty_unit.hpp), UdpPlant in a realtime session and the real-time
// loop pacing it at 10 kHz. Tests hand it a job and read back the job, the loop's events and
// figures, and (after finish()) the unit's own table.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "engine/jobs/run_metrics.hpp"
#include "io_test_support.hpp"

namespace shakelab::io::testing {

// As a lab runs them: both real-time, the unit above the loop (the loop busy-waits for the
// unit's answer, so on a shared core the unit must be able to preempt it).
inline constexpr int kLoopPriority = 80;
inline constexpr int kUnitPriority = 81;

/// The tests' thresholds are wider than a lab's defaults (5 cycles, 5 ms) so that a shared,
/// loaded machine's scheduling stalls (bursts of 10-25 cycles seen with SCHED_FIFO) cannot
/// decide an outcome; the injected faults are made longer than them. max_missed stays below
/// the deadline interlock's 100 overruns (a missed cycle waits out its reply deadline and
/// overruns), so a lost link trips `io`, not `deadline`. test_udp_plant_counting checks the
/// default of 5 exactly, without timing.
struct RigOptions {
  std::vector<FaultRule> rules;  ///< empty: a clean link
  std::uint64_t seed = 1;
  std::uint16_t external_unit_port = 0;  ///< non-zero: a unit elsewhere (a process), no thread
  int max_missed = 50;                   ///< 5 ms
  double reply_timeout_s = 80e-6;
  IoUnitConfig unit = [] {
    IoUnitConfig c = unit_config();
    c.watchdog_s = 0.1;
    return c;
  }();
};

class RealtimeRig {
 public:
  explicit RealtimeRig(const RigOptions& o = {}) {
    std::uint16_t port = o.external_unit_port;
    if (port == 0) {
      unit_ = std::make_unique<FaultyUnit>(o.unit, o.rules, o.seed, kUnitPriority);
      port = unit_->port();
    }
    UdpPlantConfig pc = plant_config(port, proto::SessionMode::kRealtime);
    pc.max_missed = o.max_missed;
    pc.reply_timeout_s = o.reply_timeout_s;
    plant_ = std::make_unique<UdpPlant>(pc);
    plant_->connect();
    rt::LoopConfig lc;
    lc.pacing = rt::Pacing::kRealtime;
    lc.sched_priority = kLoopPriority;
    lc.lock_memory = false;
    loop_ = std::make_unique<rt::Loop>(*plant_, lc);
    privileges_ = loop_->start();
    if (!privileges_.sched_fifo || (unit_ && !unit_->fifo())) {
      std::printf("[rig] SCHED_FIFO not granted: timing at normal priority\n");
    }
  }
  ~RealtimeRig() { finish(); }

  /// Runs `job` on the loop; returns it when it comes back (null after timeout_s).
  std::unique_ptr<rt::Job> run(std::unique_ptr<rt::Job> job, double timeout_s = 30.0) {
    job->on_start = [](Plant& p) {
      try {
        p.reset();
      } catch (const std::exception& e) {
        std::printf("[rig] the job's session failed: %s\n", e.what());
        throw;
      }
    };
    EXPECT_TRUE(loop_->submit(job));
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      drain();
      if (auto done = loop_->take_finished()) {
        drain();
        return done;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ADD_FAILURE() << "the job did not come back within " << timeout_s << " s";
    return nullptr;
  }
  /// Lets the loop hold the table (idle or in fault) for `s` of wall-clock time.
  void hold(double s) {
    std::this_thread::sleep_for(std::chrono::duration<double>(s));
    drain();
  }
  /// Stops the loop, then the unit: the unit's table is then safe to read.
  void finish() {
    if (loop_) loop_->stop();
    if (unit_) unit_->stop();
  }

  rt::Loop& loop() { return *loop_; }
  UdpPlant& plant() { return *plant_; }
  FaultyUnit& unit() { return *unit_; }
  const std::vector<rt::LoopEvent>& events() const { return events_; }

  void print_figures(const char* name) const {
    const LinkFigures l = plant_->link_figures();
    std::printf(
        "[%s] cycles %llu fresh %llu missed %llu late %llu lost %llu dup %llu corrupt %llu "
        "rejected %llu longest burst %llu; rtt p50 %.1f p99 %.1f p99.9 %.1f max %.1f us\n",
        name, (unsigned long long)l.cycles, (unsigned long long)l.fresh,
        (unsigned long long)l.missed, (unsigned long long)l.late, (unsigned long long)l.lost(),
        (unsigned long long)l.duplicate, (unsigned long long)l.corrupt,
        (unsigned long long)l.rejected, (unsigned long long)l.longest_missed_burst,
        l.rtt.p50_s * 1e6, l.rtt.p99_s * 1e6, l.rtt.p999_s * 1e6, l.rtt.max_s * 1e6);
  }

 private:
  void drain() {
    rt::LoopEvent e;
    while (loop_->events().try_pop(e)) events_.push_back(e);
    rt::TelemetrySample s;
    while (loop_->telemetry().try_pop(s)) {
    }
  }

  std::unique_ptr<FaultyUnit> unit_;
  std::unique_ptr<UdpPlant> plant_;
  std::unique_ptr<rt::Loop> loop_;
  std::vector<rt::LoopEvent> events_;
  rt::RtPrivileges privileges_{};
};

inline constexpr double kStroke = 0.14;

inline double max_abs_finite(const std::vector<double>& v, std::size_t n) {
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(v[i])) m = std::max(m, std::abs(v[i]));
  return m;
}

// The common end of an io trip: aborted for `io` before its end, the planned stop's command
// ramped to exactly 0 V, every fresh reading inside the stroke, the trip event, the loop in
// fault until reset; and, when the unit is a thread of the test and still alive, its table at
// rest inside the stroke.
inline void expect_io_stop(RealtimeRig& rig, const rt::Job& job, bool unit_alive = true) {
  EXPECT_EQ(job.status, rt::JobStatus::kAborted);
  EXPECT_EQ(job.abort.trip.reason, rt::TripReason::kIo)
      << rt::to_string(job.abort.trip.reason) << " (" << rt::to_string(job.abort.trip.channel)
      << ") value " << job.abort.trip.value << " at " << job.abort.t_s << " s";
  EXPECT_LT(job.samples_executed, job.setpoints.size());
  EXPECT_TRUE(job.abort.settled);
  const rt::Recording& r = job.recording;
  ASSERT_GT(r.samples, job.samples_executed);
  // The planned stop: from the trip, the last command ramps to exactly 0 V without a step.
  EXPECT_EQ(r.u[r.samples - 1], 0.0);
  for (std::size_t i = job.samples_executed; i < r.samples; ++i) {
    ASSERT_LE(std::abs(r.u[i]), std::abs(r.u[job.samples_executed - 1]) + 0.5) << i;
  }
  EXPECT_LT(max_abs_finite(r.x, r.samples), kStroke);
  // What the specimen felt: in a null stop (nothing left to close a loop on) the table still
  // carries the test's own vibration as the valve ramps to null, so the stop is judged as the
  // issue judges a shock: never above the stop limit or the test's own peak, whichever is
  // higher, and never at the valve's limit. (A loop closed on held readings through a short
  // loss drove the command from 0.74 V to 3.7 V in 5 ms and the stop to 11.2 m/s^2.)
  const auto stop = jobs::stop_metrics(job, plant::PlantParams{}.dt_s);
  ASSERT_TRUE(stop.has_value());
  const double test_peak = max_abs_finite(r.a, job.samples_executed);
  std::printf("io stop: mode %s, plan %.2f m/s^2 over %.3f s, stop accel %.2f m/s^2 measured "
              "(test's own peak %.2f), valve saturated %.4f s, %.3f s\n",
              rt::to_string(stop->mode), stop->planned_decel_m_s2, job.abort.planned_duration_s,
              stop->peak_stop_accel_m_s2, test_peak, stop->valve_saturated_s, stop->duration_s);
  if (std::isfinite(stop->peak_stop_accel_m_s2) && !stop->above_limit)
    EXPECT_LE(stop->peak_stop_accel_m_s2, std::max(job.limits.stop_accel_limit_m_s2, test_peak));
  EXPECT_LE(stop->planned_decel_m_s2, job.limits.stop_accel_limit_m_s2);
  EXPECT_EQ(stop->valve_saturated_s, 0.0);
  bool trip_event = false;
  for (const auto& e : rig.events()) {
    trip_event |= e.type == rt::LoopEventType::kInterlockTrip && e.reason == rt::TripReason::kIo;
  }
  EXPECT_TRUE(trip_event);
  // In fault until reset, then idle.
  EXPECT_EQ(rig.loop().state(), rt::LoopState::kFault);
  rig.hold(0.3);
  EXPECT_EQ(rig.loop().state(), rt::LoopState::kFault);
  ASSERT_TRUE(rig.loop().reset_fault());
  // Idle, the loop's centering PD (a 0.22 s time constant) pulls the table from where the stop
  // locked it back to centre: with a unit to read, let it settle before the unit's table is
  // judged at rest (stopped at 4 cm off centre, it is still moving at 0.18 m/s after 50 ms).
  rig.hold(unit_alive ? 1.2 : 0.05);
  EXPECT_EQ(rig.loop().state(), rt::LoopState::kIdle);
  rig.finish();
  if (unit_alive) {
    const auto& s = rig.unit().unit().plant().true_state();
    EXPECT_LT(std::abs(s.x_m[0]), kStroke) << "inside the stroke";
    EXPECT_LT(std::abs(s.v_m_s[0]), 0.02) << "at rest";
  }
}

}  // namespace shakelab::io::testing

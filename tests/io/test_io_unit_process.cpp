// Through `shakelab io-unit`, the emulator as a process of its own: a lockstep run equals the
// in-process simulator; a realtime run survives nothing of a killed unit but the planned stop;
// and a controller killed with SIGKILL mid-run leaves the unit to ramp its valve to 0 V within
// watchdog_ms plus the ramp and to hold the table at rest without touching the end stops.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "../engine/io/realtime_rig.hpp"
#include "unit_process.hpp"

namespace shakelab::io {
namespace {

using testing::compare;
using testing::UnitProcess;

TEST(IoUnitProcess, LockstepOpenLoopAndFlTvcMatchTheSimulator) {
  const NoiseSettings noise{true, 5};
  UnitProcess unit({"--noise", "--seed", "5"});
  UdpPlant udp(testing::plant_config(unit.port(), proto::SessionMode::kLockstep));
  udp.connect();
  const plant::PlantParams pp;
  // Open loop with the unit's noise: the table and the commands bit for bit, every reading
  // within one rounding of the simulator's.
  {
    SimulatedPlant sim(pp, noise);
    auto a = testing::open_loop_job();
    testing::prepare_start(*a, noise);
    ASSERT_EQ(rt::run_blocking(sim, *a, testing::fast_loop()), rt::JobStatus::kCompleted);
    auto b = testing::open_loop_job();
    testing::prepare_start(*b, noise);
    ASSERT_EQ(rt::run_blocking(udp, *b, testing::fast_loop()), rt::JobStatus::kCompleted);
    EXPECT_EQ(a->recording.t, b->recording.t);
    EXPECT_EQ(a->recording.u, b->recording.u);
    for (auto [name, x, y] : {std::tuple{"a", &a->recording.a, &b->recording.a},
                              {"x", &a->recording.x, &b->recording.x},
                              {"ysp", &a->recording.ysp, &b->recording.ysp}}) {
      const auto d = compare(*x, *y);
      testing::print_diff("process", name, d);
      EXPECT_LE(d.max_rel, 4.6e-16) << name;
    }
  }
  // FL+TVC closed loop, the unit's noise on: equal to rounding, fed back.
  {
    SimulatedPlant sim(pp, noise);
    auto a = testing::fl_tvc_job();
    testing::prepare_start(*a, noise);
    ASSERT_EQ(rt::run_blocking(sim, *a, testing::fast_loop()), rt::JobStatus::kCompleted);
    auto b = testing::fl_tvc_job();
    testing::prepare_start(*b, noise);
    ASSERT_EQ(rt::run_blocking(udp, *b, testing::fast_loop()), rt::JobStatus::kCompleted);
    for (auto [name, x, y] : {std::tuple{"u", &a->recording.u, &b->recording.u},
                              {"a", &a->recording.a, &b->recording.a},
                              {"err", &a->recording.err, &b->recording.err}}) {
      const auto d = compare(*x, *y);
      testing::print_diff("process", name, d);
      EXPECT_LE(d.max_rel, 1e-9) << name;
    }
    const double ra = jobs::run_metrics(*a, pp.dt_s).accel_error_rms_m_s2;
    const double rb = jobs::run_metrics(*b, pp.dt_s).accel_error_rms_m_s2;
    std::printf("[process] fl_tvc with noise: rms error %.15g (simulator) %.15g (udp) m/s^2\n", ra,
                rb);
    EXPECT_NEAR(ra, rb, 1e-9 * ra);
  }
  const LinkFigures l = udp.link_figures();
  std::printf("[process] lockstep rtt p50 %.1f p99 %.1f p99.9 %.1f us, retransmits %llu\n",
              l.rtt.p50_s * 1e6, l.rtt.p99_s * 1e6, l.rtt.p999_s * 1e6,
              static_cast<unsigned long long>(l.retransmits));
  EXPECT_EQ(l.missed, 0u);
}

TEST(IoUnitProcess, AKilledUnitEndsTheRunInTheIoStop) {
  UnitProcess unit({});
  testing::RigOptions o;
  o.external_unit_port = unit.port();
  testing::RealtimeRig rig(o);
  auto run = testing::fl_tvc_job(3.0);
  std::thread killer([&] {
    while (rig.loop().state() != rt::LoopState::kRunning) usleep(1000);
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    unit.kill(SIGKILL);
  });
  auto job = rig.run(std::move(run));
  killer.join();
  ASSERT_TRUE(job);
  rig.print_figures("unit killed");
  testing::expect_io_stop(rig, *job, false);
}

TEST(IoUnitProcess, AKilledControllerLeavesTheUnitToRampAndHold) {
  UnitProcess unit({});
  (void)testing::small_identification();  // computed before the fork, inherited by the child
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The controller: a realtime run, as the server would do it, until it is killed.
    ::close(ready[0]);
    testing::RigOptions o;
    o.external_unit_port = unit.port();
    testing::RealtimeRig rig(o);
    auto job = testing::fl_tvc_job(6.0);
    job->on_start = [](Plant& p) { p.reset(); };
    rig.loop().submit(job);
    while (rig.loop().state() != rt::LoopState::kRunning) usleep(1000);
    usleep(800'000);  // well into the run, the table moving
    const char c = 'r';
    (void)!write(ready[1], &c, 1);
    pause();
    _exit(0);
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ::kill(child, SIGKILL);
  const double killed_s = static_cast<double>(monotonic_ns()) * 1e-9;
  int status = 0;
  waitpid(child, &status, 0);

  std::vector<nlohmann::json> seen;
  const nlohmann::json rest = unit.wait_for("table_at_rest", 10.0, &seen);
  nlohmann::json trip, zero;
  for (const auto& e : seen) {
    if (e["event"] == "watchdog_tripped") trip = e;
    if (e["event"] == "valve_at_zero") zero = e;
  }
  ASSERT_FALSE(trip.is_null()) << "no watchdog trip";
  ASSERT_FALSE(zero.is_null());
  ASSERT_FALSE(rest.is_null());
  const double since_kill_trip_ms = (trip["monotonic_s"].get<double>() - killed_s) * 1e3;
  const double since_kill_zero_ms = (zero["monotonic_s"].get<double>() - killed_s) * 1e3;
  std::printf(
      "[watchdog] tripped %.2f ms after the last command (%.2f ms after the kill), valve at 0 V "
      "%.2f ms after the last command (%.2f ms after the kill); valve was %.3f V, table moving "
      "at %.3f m/s; at rest at x = %.4f m, max |x| %.4f m, end-stop buffer at %.4f m\n",
      trip["since_last_command_ms"].get<double>(), since_kill_trip_ms,
      zero["since_last_command_ms"].get<double>(), since_kill_zero_ms,
      trip["valve_v"].get<double>(), trip["v_m_s"].get<double>(), rest["x_m"].get<double>(),
      rest["max_abs_x_m"].get<double>(), rest["end_stop_contact_m"].get<double>());
  // The trip comes at the latest watchdog_ms (plus the unit's own scheduling) after the kill.
  // It may come before it: on a loaded machine the controller can stall for 5 ms before the
  // kill, and the unit rightly trips on that silence (since_last_command_ms still >= 5).
  EXPECT_LE(since_kill_trip_ms, 5.0 + 20.0);
  if (since_kill_trip_ms < 0.0)
    std::printf("[watchdog] the controller fell silent %.2f ms before the kill (machine load)\n",
                trip["since_last_command_ms"].get<double>() - since_kill_trip_ms);
  EXPECT_GE(trip["since_last_command_ms"].get<double>(), 5.0);
  // Valve at 0 V within watchdog + ramp (5 + 100 ms); the unit's own wake-ups on a loaded
  // machine may add to it, so the bound allows 20 ms of scheduling, and the figure is printed.
  EXPECT_LE(zero["since_last_command_ms"].get<double>(), 5.0 + 100.0 + 20.0);
  EXPECT_EQ(zero["valve_v"].get<double>(), 0.0);
  EXPECT_LT(rest["max_abs_x_m"].get<double>(), rest["end_stop_contact_m"].get<double>());
  EXPECT_LT(std::abs(rest["v_m_s"].get<double>()), 1e-3);
  EXPECT_LT(std::abs(rest["x_m"].get<double>()), 0.14);
}

}  // namespace
}  // namespace shakelab::io

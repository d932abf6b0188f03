// Lockstep over loopback: the same job run on the in-process simulator and through UdpPlant
// and an I/O-unit emulator gives the same signals. The commands and the unit's own table are
// bit-identical; each measured signal differs from the simulator's only by the calibration
// round trip V = SI/g on the unit, SI = g V on the controller (at most one unit in the last
// place per sample, test_channel_map), and in closed loop that difference feeds back. The
// bounds below are that argument with margin, and the figures are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io_test_support.hpp"

namespace shakelab::io {
namespace {

using testing::compare;
using testing::Diff;
using testing::FaultyUnit;

struct Pair {
  std::unique_ptr<rt::Job> sim, udp;
  LinkFigures link;
};

template <typename MakeJob>
Pair run_both(MakeJob make, NoiseSettings noise) {
  Pair p;
  const plant::PlantParams pp;
  SimulatedPlant sim(pp, noise);
  p.sim = make();
  testing::prepare_start(*p.sim, noise);
  EXPECT_EQ(rt::run_blocking(sim, *p.sim, testing::fast_loop()), rt::JobStatus::kCompleted);

  FaultyUnit unit(testing::unit_config(noise));
  UdpPlant udp(testing::plant_config(unit.port(), proto::SessionMode::kLockstep));
  udp.connect();
  p.udp = make();
  testing::prepare_start(*p.udp, noise);
  EXPECT_EQ(rt::run_blocking(udp, *p.udp, testing::fast_loop()), rt::JobStatus::kCompleted);
  p.link = udp.link_figures();
  return p;
}

void expect_same_time_axis(const rt::Recording& a, const rt::Recording& b) {
  ASSERT_EQ(a.samples, b.samples);
  for (std::size_t i = 0; i < a.samples; ++i) ASSERT_EQ(a.t[i], b.t[i]) << i;
}

TEST(UdpLockstep, OpenLoopDriveMatchesTheSimulator) {
  const NoiseSettings noise{true, 5};  // the unit's noise, seeded per job like the simulator's
  const Pair p = run_both([] { return testing::open_loop_job(); }, noise);
  const rt::Recording& a = p.sim->recording;
  const rt::Recording& b = p.udp->recording;
  expect_same_time_axis(a, b);
  // Commands do not depend on the measurements: identical, so is the unit's table.
  EXPECT_EQ(a.u, b.u);
  for (auto [name, x, y] : {std::tuple{"a", &a.a, &b.a},
                            {"x", &a.x, &b.x},
                            {"ysp", &a.ysp, &b.ysp},
                            {"err", &a.err, &b.err}}) {
    const Diff d = compare(*x, *y);
    testing::print_diff("open", name, d);
    EXPECT_LE(d.max_rel, 2.3e-16 * 2) << name;  // one rounding of each sample, relative to peak
  }
  EXPECT_EQ(p.link.missed, 0u);
  EXPECT_EQ(p.link.fresh, p.link.cycles);
}

TEST(UdpLockstep, FlTvcRunMatchesTheSimulator) {
  const Pair p = run_both([] { return testing::fl_tvc_job(); }, NoiseSettings{});
  const rt::Recording& a = p.sim->recording;
  const rt::Recording& b = p.udp->recording;
  expect_same_time_axis(a, b);
  // Closed loop: the last-place differences of the readings feed back through FL and TVC.
  // A stable loop keeps them at rounding level; a cycle off by one would be ~1e-1.
  for (auto [name, x, y] : {std::tuple{"u", &a.u, &b.u},
                            {"a", &a.a, &b.a},
                            {"x", &a.x, &b.x},
                            {"err", &a.err, &b.err},
                            {"dp", &a.dp, &b.dp}}) {
    const Diff d = compare(*x, *y);
    testing::print_diff("fl_tvc", name, d);
    EXPECT_LE(d.max_rel, 1e-9) << name;
  }
  const auto ma = jobs::run_metrics(*p.sim, 1e-4);
  const auto mb = jobs::run_metrics(*p.udp, 1e-4);
  std::printf("[lockstep] fl_tvc rms error: simulator %.17g, udp %.17g m/s^2\n",
              ma.accel_error_rms_m_s2, mb.accel_error_rms_m_s2);
  EXPECT_NEAR(ma.accel_error_rms_m_s2, mb.accel_error_rms_m_s2, 1e-9 * ma.accel_error_rms_m_s2);
  EXPECT_LT(ma.accel_error_rms_m_s2, 0.2);  // a real tracking run, not a trivial one
  EXPECT_EQ(p.link.missed, 0u);
}

TEST(UdpLockstep, TwoRunsOverUdpAreBitIdentical) {
  const NoiseSettings noise{true, 9};
  FaultyUnit unit(testing::unit_config(noise));
  UdpPlant udp(testing::plant_config(unit.port(), proto::SessionMode::kLockstep));
  udp.connect();
  std::unique_ptr<rt::Job> jobs[2];
  for (auto& j : jobs) {
    j = testing::fl_tvc_job(1.0);
    testing::prepare_start(*j, noise);
    ASSERT_EQ(rt::run_blocking(udp, *j, testing::fast_loop()), rt::JobStatus::kCompleted);
  }
  EXPECT_EQ(jobs[0]->recording.a, jobs[1]->recording.a);
  EXPECT_EQ(jobs[0]->recording.u, jobs[1]->recording.u);
  EXPECT_EQ(udp.link_figures().handshakes, 3u);  // connect + one new session per job
}

TEST(UdpLockstep, TheLoopRunsALockstepPlantFastButARealtimeOneOnlyPaced) {
  FaultyUnit unit(testing::unit_config());
  UdpPlant lockstep(testing::plant_config(unit.port(), proto::SessionMode::kLockstep));
  EXPECT_TRUE(lockstep.supports_fast_pacing());
  EXPECT_EQ(lockstep.kind(), PlantKind::kHardware);
  UdpPlant realtime(testing::plant_config(unit.port(), proto::SessionMode::kRealtime));
  EXPECT_FALSE(realtime.supports_fast_pacing());
  auto job = testing::open_loop_job(0.5);
  EXPECT_EQ(rt::run_blocking(realtime, *job, testing::fast_loop()), rt::JobStatus::kRefused);
}

}  // namespace
}  // namespace shakelab::io

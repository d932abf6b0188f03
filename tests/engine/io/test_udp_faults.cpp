// Faults of the link in realtime sessions, through an injector between UdpPlant and the
// I/O-unit emulator, each run by the real-time loop at 10 kHz: loss (random 1 % and 10 %, and
// a burst), corrupt datagrams, a delay spike, a unit that stops answering, and a unit of
// another protocol version. Every fault beyond max_missed ends in the planned stop for a lost
// measurement (the last command ramped to 0 V), the run aborted with reason `io`, the table in
// fault until reset, and the unit's table at rest inside the stroke. Loss that stays under
// max_missed in a row is ridden through and counted. The figures are printed; the assertions
// are on outcomes and counts, never on latency (the machine is shared and loaded).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/rt/interlocks.hpp"
#include "realtime_rig.hpp"

namespace shakelab::io {
namespace {

using testing::expect_io_stop;
using testing::RealtimeRig;
using testing::RigOptions;
using Rule = testing::FaultRule;
using testing::Dir;

std::unique_ptr<rt::Job> run_job(double s = 2.0) { return testing::fl_tvc_job(s); }

TEST(UdpFaults, CleanRealtimeRunCompletes) {
  RealtimeRig rig;
  auto job = rig.run(run_job());
  ASSERT_TRUE(job);
  rig.print_figures("clean");
  EXPECT_EQ(job->status, rt::JobStatus::kCompleted);
  EXPECT_LT(jobs::run_metrics(*job, 1e-4).accel_error_rms_m_s2, 0.5);
  rig.finish();  // the loop keeps cycling while idle: read the counters once it has stopped
  const LinkFigures l = rig.plant().link_figures();
  EXPECT_EQ(l.fresh + l.missed, l.cycles);
  EXPECT_GT(l.rtt.count, 10000u);
}

TEST(UdpFaults, BurstOfLossTripsIo) {
  RigOptions o;
  o.rules = {Rule{Dir::kToController, 8000, 8400, 1.0}};  // 40 ms without readings at 0.8 s
  RealtimeRig rig(o);
  auto job = rig.run(run_job());
  ASSERT_TRUE(job);
  rig.print_figures("burst");
  // The trip comes max_missed (50) cycles into the burst.
  EXPECT_GE(job->abort.t_s, 0.8);
  EXPECT_LE(job->abort.t_s, 0.8 + 0.005 + 1e-3);
  EXPECT_GE(rig.plant().link_figures().longest_missed_burst, 50u);
  expect_io_stop(rig, *job);
}

TEST(UdpFaults, OnePercentRandomLossIsRiddenThroughAndCounted) {
  // 1 % each way: about 2 % of cycles miss their reading, each time once or twice in a row;
  // five in a row has a chance of 3e-9 per cycle, so even the lab default would ride it.
  RigOptions o;
  o.rules = {Rule{Dir::kBoth, 1, UINT64_MAX, 0.01}};
  RealtimeRig rig(o);
  auto job = rig.run(run_job());
  ASSERT_TRUE(job);
  rig.print_figures("loss1%");
  EXPECT_EQ(job->status, rt::JobStatus::kCompleted);
  const LinkFigures l = rig.plant().link_figures();
  EXPECT_GE(l.missed, rig.unit().counters().dropped.load() / 2);
  EXPECT_GT(l.missed, 100u);
  EXPECT_LT(jobs::run_metrics(*job, 1e-4).accel_error_rms_m_s2, 0.5);
}

TEST(UdpFaults, TenPercentRandomLossTripsIo) {
  // 10 % each way: 19 % of cycles miss, and five in a row come about every 0.4 s: with the
  // lab's max_missed of 5 this link is not fit to run (the machine's stalls only hasten it).
  RigOptions o;
  o.rules = {Rule{Dir::kBoth, 1, UINT64_MAX, 0.10}};
  o.max_missed = 5;
  RealtimeRig rig(o);
  auto job = rig.run(run_job());
  ASSERT_TRUE(job);
  rig.print_figures("loss10%");
  expect_io_stop(rig, *job);
}

TEST(UdpFaults, CorruptReadingsAreRefusedAndTripIo) {
  RigOptions o;
  o.rules = {Rule{Dir::kToController, 6000, 6400, 0.0, 1.0}};
  RealtimeRig rig(o);
  auto job = rig.run(run_job());
  ASSERT_TRUE(job);
  rig.print_figures("corrupt");
  EXPECT_GE(rig.plant().link_figures().corrupt, 40u);  // refused by CRC, never used
  EXPECT_GE(job->abort.t_s, 0.6);
  EXPECT_LE(job->abort.t_s, 0.6 + 0.005 + 1e-3);
  expect_io_stop(rig, *job);
}

TEST(UdpFaults, DelaySpikeMakesReadingsLateAndTripsIo) {
  RigOptions o;
  o.rules = {Rule{Dir::kToController, 7000, 7400, 0.0, 0.0, 0.05}};  // 50 ms late
  RealtimeRig rig(o);
  auto job = rig.run(run_job());
  ASSERT_TRUE(job);
  rig.print_figures("delay");
  EXPECT_GT(rig.plant().link_figures().late, 0u);  // they did come, after their cycle
  expect_io_stop(rig, *job);
}

TEST(UdpFaults, AUnitThatStopsAnsweringTripsIo) {
  RealtimeRig rig;
  auto job = testing::fl_tvc_job(3.0);
  std::thread killer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    rig.unit().stop();  // the unit dies mid-run
  });
  auto done = rig.run(std::move(job));
  killer.join();
  ASSERT_TRUE(done);
  rig.print_figures("unit gone");
  EXPECT_EQ(rig.plant().link_figures().fault, LinkFault::kMissed);
  // Nothing came back after the trip: the stop ran open loop on NaN readings, never on old ones.
  const rt::Recording& r = done->recording;
  EXPECT_TRUE(std::isnan(r.x[r.samples - 1]));
  expect_io_stop(rig, *done, false);
}

TEST(UdpFaults, AUnitOfAnotherVersionIsRefusedBeforeMotion) {
  // A unit that answers every HELLO as version 2 would.
  UdpSocket fake(Endpoint::parse("127.0.0.1:0"));
  std::atomic<bool> stop{false};
  std::atomic<int> commands{0};
  std::thread t([&] {
    std::uint8_t buf[proto::kMaxDatagramBytes];
    while (!stop) {
      if (!fake.wait_readable(5'000'000)) continue;
      Endpoint from;
      const long n = fake.receive(buf, &from);
      if (n < 8) continue;
      if (buf[6] == static_cast<std::uint8_t>(proto::MessageType::kCommand)) ++commands;
      proto::HelloAck a;
      a.channel_count = 8;
      std::uint8_t out[proto::kMaxDatagramBytes];
      const std::size_t len = proto::encode(a, out);
      out[4] = 2;
      const std::uint32_t c = proto::crc32({out, len - 4});
      for (int i = 0; i < 4; ++i) out[len - 4 + i] = static_cast<std::uint8_t>(c >> (8 * i));
      (void)fake.send_to({out, len}, from);
    }
  });
  UdpPlant plant(testing::plant_config(fake.local().port(), proto::SessionMode::kRealtime));
  try {
    plant.connect();
    ADD_FAILURE() << "a version-2 unit was accepted";
  } catch (const HandshakeError& e) {
    EXPECT_NE(std::string(e.what()).find("speaks protocol version 2"), std::string::npos)
        << e.what();
  }
  // No session: the plant reports an io fault, and a job cannot start on it.
  EXPECT_TRUE(plant.read().io_fault);
  auto job = testing::fl_tvc_job(0.5);
  job->on_start = [](Plant& p) { p.reset(); };
  rt::LoopConfig lc;
  lc.pacing = rt::Pacing::kRealtime;
  lc.sched_priority = 0;
  lc.lock_memory = false;
  EXPECT_THROW(rt::run_blocking(plant, *job, lc), HandshakeError);
  EXPECT_EQ(job->cycles_executed, 0u);
  stop = true;
  t.join();
  EXPECT_EQ(commands.load(), 0);  // refused before any motion
}

TEST(UdpFaults, TheIoInterlockTripsOnAFailedLinkFirst) {
  rt::InterlockChecker checker;
  rt::InterlockLimits limits;
  ASSERT_TRUE(checker.arm(limits, 1e-4));
  Measurements m;
  m.x_m = std::nan("");  // a lost link's readings may be anything: io is named, not sensor
  m.io_fault = true;
  m.stale_cycles = 5;
  const rt::Trip t = checker.check(m, {});
  EXPECT_EQ(t.reason, rt::TripReason::kIo);
  EXPECT_EQ(t.value, 5.0);
  EXPECT_STREQ(rt::to_string(rt::TripReason::kIo), "io");
}

}  // namespace
}  // namespace shakelab::io

// The I/O-unit emulator's logic, driven with a fake clock and no socket: the handshake and its
// refusals, commands stepping exactly the in-process simulator, duplicates and gaps, the
// watchdog's ramp to 0 V and the table coming to rest inside the stroke, latching, stop and
// disable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/io/io_unit.hpp"

namespace shakelab::io {
namespace {

using proto::UnitState;

constexpr std::int64_t kPeriod = 100'000;  // ns

Endpoint peer(std::uint16_t port) { return Endpoint::parse("127.0.0.1:" + std::to_string(port)); }

IoUnitConfig unit_config() {
  IoUnitConfig c;
  c.channels = ChannelMap::from_sensors(c.plant.sensors);
  return c;
}

struct Harness {
  explicit Harness(IoUnitConfig c = unit_config()) : unit(c) {}
  IoUnit unit;
  std::int64_t now = 1'000'000'000;
  Endpoint from = peer(40000);
  std::uint32_t session = 77;
  std::uint64_t seq = 0;
  std::uint8_t buf[proto::kMaxDatagramBytes];

  std::size_t send(std::span<const std::uint8_t> d) { return unit.on_datagram(d, from, now, buf); }

  proto::HelloAck hello(proto::SessionMode mode = proto::SessionMode::kLockstep,
                        std::uint8_t flags = proto::kHelloResetPlant, std::uint16_t channels = 8,
                        std::uint32_t period = 100000) {
    proto::Hello h;
    h.header.session_id = session;
    h.mode = mode;
    h.flags = flags;
    h.channel_count = channels;
    h.cycle_period_ns = period;
    std::uint8_t d[proto::kHelloBytes];
    const std::size_t n = proto::encode(h, d);
    proto::HelloAck a;
    const std::size_t r = send({d, n});
    EXPECT_GT(r, 0u);
    EXPECT_EQ(proto::decode({buf, r}, a), proto::DecodeError::kNone);
    seq = 0;
    return a;
  }

  // Sends the next command and returns the reading (seq 0 in the header when none came).
  proto::Reading command(double v, std::uint32_t flags = proto::kCmdEnable,
                         std::uint64_t skip = 0) {
    seq += 1 + skip;
    return command_at(seq, v, flags);
  }
  proto::Reading command_at(std::uint64_t k, double v, std::uint32_t flags = proto::kCmdEnable) {
    proto::Command c;
    c.header.session_id = session;
    c.header.seq = k;
    c.valve_v = v;
    c.flags = flags;
    std::uint8_t d[proto::kCommandBytes];
    const std::size_t n = proto::encode(c, d);
    proto::Reading r;
    const std::size_t len = send({d, n});
    if (len == 0) return r;
    EXPECT_EQ(proto::decode({buf, len}, r), proto::DecodeError::kNone);
    return r;
  }

  // Realtime: one command per period of fake time.
  proto::Reading tick(double v) {
    now += kPeriod;
    unit.on_time(now);
    return command(v);
  }

  std::vector<UnitEvent> events() {
    std::vector<UnitEvent> out;
    UnitEvent e;
    while (unit.pop_event(e)) out.push_back(e);
    return out;
  }
};

TEST(IoUnit, HandshakeAcceptsAndDescribesTheUnit) {
  Harness h;
  const proto::HelloAck a = h.hello();
  EXPECT_EQ(a.result, proto::HelloResult::kAccepted);
  EXPECT_EQ(a.header.session_id, 77u);
  EXPECT_EQ(a.header.unit_id, 1u);
  EXPECT_EQ(a.channel_count, 8);
  EXPECT_EQ(a.cycle_period_ns, 100000u);
  EXPECT_EQ(a.watchdog_us, 5000u);
  EXPECT_EQ(a.ramp_us, 100000u);
  EXPECT_EQ(a.valve_limit_v, 10.0);
  EXPECT_EQ(a.sample.state, UnitState::kReady);
  EXPECT_EQ(a.sample.channel_count, 8);
  // At rest at mid-stroke: P1 = Ps/2 = 14 MPa is 3.5 V on a 4 MPa/V transducer.
  EXPECT_EQ(a.sample.volts[0], 0.0);
  EXPECT_DOUBLE_EQ(a.sample.volts[3], 3.5);
  EXPECT_EQ(h.unit.state(), UnitState::kReady);
}

TEST(IoUnit, HandshakeRefusesWhatItCannotServe) {
  Harness h;
  EXPECT_EQ(h.hello(proto::SessionMode::kLockstep, 0, 7).result,
            proto::HelloResult::kChannelMismatch);
  EXPECT_EQ(h.hello(proto::SessionMode::kLockstep, 0, 8, 200000).result,
            proto::HelloResult::kPeriodMismatch);
  IoUnitConfig rt_only = unit_config();
  rt_only.capabilities = proto::kCapRealtime;
  Harness r(rt_only);
  EXPECT_EQ(r.hello(proto::SessionMode::kLockstep).result, proto::HelloResult::kModeUnsupported);
  EXPECT_EQ(h.unit.state(), UnitState::kIdle);  // nothing opened by a refusal

  // Another controller while a session is live: busy. The same controller may start again.
  ASSERT_EQ(h.hello(proto::SessionMode::kRealtime, 0).result, proto::HelloResult::kAccepted);
  h.command(0.0);
  h.from = peer(40001);
  h.session = 78;
  EXPECT_EQ(h.hello(proto::SessionMode::kRealtime, 0).result, proto::HelloResult::kBusy);
  h.from = peer(40000);
  EXPECT_EQ(h.hello(proto::SessionMode::kRealtime, 0).result, proto::HelloResult::kAccepted);
}

TEST(IoUnit, AControllerOfAnotherVersionIsToldInOurs) {
  Harness h;
  proto::Hello hello;
  hello.header.session_id = 5;
  hello.channel_count = 8;
  std::uint8_t d[proto::kHelloBytes];
  const std::size_t n = proto::encode(hello, d);
  d[4] = 2;  // a version-2 controller
  const std::uint32_t c = proto::crc32({d, n - 4});
  for (int i = 0; i < 4; ++i) d[n - 4 + i] = static_cast<std::uint8_t>(c >> (8 * i));
  const std::size_t r = h.send({d, n});
  ASSERT_GT(r, 0u);
  proto::HelloAck a;
  ASSERT_EQ(proto::decode({h.buf, r}, a), proto::DecodeError::kNone);
  EXPECT_EQ(a.header.version, proto::kVersion);
  EXPECT_EQ(a.result, proto::HelloResult::kVersionMismatch);
  EXPECT_EQ(h.unit.state(), UnitState::kIdle);
}

TEST(IoUnit, CommandsStepTheSimulatorExactly) {
  IoUnitConfig cfg = unit_config();
  cfg.noise = {true, 11};
  Harness h(cfg);
  h.hello();
  SimulatedPlant sim(cfg.plant);  // as the loop's on_start prepares a job
  sim.reset();
  sim.set_noise(cfg.noise);
  for (int k = 0; k < 3000; ++k) {
    const double u = 2.0 * std::sin(2 * 3.14159265358979 * 7.0 * k * 1e-4) + 0.3;
    const proto::Reading r = h.command(u);
    sim.write(u);
    sim.advance();
    ASSERT_EQ(r.header.seq, static_cast<std::uint64_t>(k + 1));
    ASSERT_EQ(r.sample.tick, static_cast<std::uint64_t>(k + 1));
    ASSERT_EQ(r.sample.state, UnitState::kActive);
    ASSERT_EQ(r.sample.valve_out_v, sim.read().valve_cmd_v);
    // The unit's table is the in-process table, bit for bit; its volts are the SI readings
    // through the map (checked in test_channel_map).
    ASSERT_EQ(h.unit.plant().true_state().x_m[0], sim.true_state().x_m[0]) << k;
    ASSERT_EQ(h.unit.plant().true_state().p1_pa, sim.true_state().p1_pa) << k;
    ASSERT_EQ(h.unit.plant().read().a_m_s2, sim.read().a_m_s2) << k;
  }
  EXPECT_GT(std::abs(sim.true_state().x_m[0]), 1e-4);  // it moved
}

TEST(IoUnit, RepeatsAreAnsweredFromTheCacheAndGapsCaughtUp) {
  Harness h;
  h.hello();
  const proto::Reading first = h.command(1.0);
  const proto::Reading again = h.command_at(1, 1.0);
  EXPECT_EQ(again.sample.tick, first.sample.tick);
  EXPECT_EQ(again.sample.volts, first.sample.volts);
  EXPECT_EQ(h.unit.counters().duplicates, 1u);
  const proto::Reading skipped = h.command(1.0, proto::kCmdEnable, 2);  // cycles 2, 3 never came
  EXPECT_EQ(skipped.header.seq, 4u);
  EXPECT_EQ(skipped.sample.tick, 4u);  // time stays aligned with the controller's cycles
  EXPECT_NE(skipped.sample.status & proto::kStatusCommandGap, 0);
  EXPECT_EQ(h.unit.counters().gap_cycles, 2u);
  EXPECT_EQ(h.command_at(3, 1.0).header.seq, 0u);  // older than the last: dropped
  EXPECT_EQ(h.unit.counters().stale, 1u);
}

TEST(IoUnit, InvalidDatagramsAreCountedAndNeverAnswered) {
  Harness h;
  h.hello();
  proto::Command c;
  c.header.session_id = h.session;
  c.header.seq = 1;
  c.valve_v = std::nan("");
  std::uint8_t d[proto::kCommandBytes];
  std::size_t n = proto::encode(c, d);
  EXPECT_EQ(h.send({d, n}), 0u);  // NaN is not a valid command
  c.valve_v = 1.0;
  n = proto::encode(c, d);
  d[30] ^= 0x10;
  EXPECT_EQ(h.send({d, n}), 0u);  // bad CRC
  c.header.session_id = 999;
  n = proto::encode(c, d);
  EXPECT_EQ(h.send({d, n}), 0u);  // another session
  EXPECT_EQ(h.unit.counters().corrupt, 2u);
  EXPECT_EQ(h.unit.counters().rejected, 1u);
  EXPECT_EQ(h.unit.state(), UnitState::kReady);
}

TEST(IoUnit, WatchdogRampsToZeroAndHoldsTheTableAtRest) {
  Harness h;
  h.hello(proto::SessionMode::kRealtime, 0);
  // Drive the table at 0.11 m/s (0.5 V on 0.226 (m/s)/V) for 0.2 s, then the controller dies.
  for (int k = 0; k < 2000; ++k) ASSERT_EQ(h.tick(0.5).sample.state, UnitState::kActive);
  const double v_before = h.unit.plant().true_state().v_m_s[0];
  EXPECT_GT(v_before, 0.05);
  const std::int64_t last_cmd = h.now;
  // 4.9 ms of silence: nothing happens yet.
  h.now = last_cmd + 4'900'000;
  h.unit.on_time(h.now);
  EXPECT_EQ(h.unit.state(), UnitState::kActive);
  // Past 5 ms: the watchdog trips, the unit's own clock ramps the valve to 0 V and holds.
  for (std::int64_t t = last_cmd + 5'000'000; t < last_cmd + 3'000'000'000; t += 1'000'000) {
    h.now = t;
    h.unit.on_time(t);
  }
  const auto ev = h.events();
  const UnitEvent* trip = nullptr;
  const UnitEvent* zero = nullptr;
  const UnitEvent* rest = nullptr;
  for (const auto& e : ev) {
    if (e.type == UnitEventType::kWatchdogTripped) trip = &e;
    if (e.type == UnitEventType::kValveAtZero) zero = &e;
    if (e.type == UnitEventType::kTableAtRest) rest = &e;
  }
  ASSERT_TRUE(trip && zero && rest);
  EXPECT_GE(trip->since_last_command_s, 5e-3);
  EXPECT_LE(trip->since_last_command_s, 6e-3 + 1e-9);  // detected within the 1 ms clock step
  // Valve at 0 V within watchdog + ramp (+ one detection step and one period).
  EXPECT_LE(zero->since_last_command_s, 5e-3 + 0.1 + 1e-3 + 1e-4 + 1e-9);
  EXPECT_EQ(zero->valve_v, 0.0);
  // The table stops without touching the end-stop buffer: the valve's flow stops in 0.1 s.
  EXPECT_LT(rest->max_abs_x_m, rest->end_stop_contact_m);
  EXPECT_LT(std::abs(rest->v_m_s), 1e-3);
  EXPECT_EQ(h.unit.state(), UnitState::kSafeHold);
  EXPECT_EQ(h.unit.valve_output_v(), 0.0);
  // Latched: commands are answered with the state and not obeyed.
  const double x_rest = h.unit.plant().true_state().x_m[0];
  const proto::Reading r = h.command(3.0);
  EXPECT_EQ(r.sample.state, UnitState::kSafeHold);
  EXPECT_NE(r.sample.status & proto::kStatusWatchdogTripped, 0);
  EXPECT_EQ(r.sample.valve_out_v, 0.0);
  EXPECT_EQ(h.unit.plant().true_state().x_m[0], x_rest);
  // A new session clears it.
  h.session = 78;
  EXPECT_EQ(h.hello(proto::SessionMode::kRealtime, 0).result, proto::HelloResult::kAccepted);
  EXPECT_EQ(h.unit.state(), UnitState::kReady);
}

TEST(IoUnit, LockstepWaitsForTheControllerButNotForever) {
  Harness h;
  h.hello(proto::SessionMode::kLockstep);
  h.command(0.2);
  const std::int64_t last = h.now;
  h.unit.on_time(last + 500'000'000);  // half a second between commands: fine in lockstep
  EXPECT_EQ(h.unit.state(), UnitState::kActive);
  h.unit.on_time(last + 1'000'000'001);
  EXPECT_EQ(h.unit.state(), UnitState::kRampDown);
}

TEST(IoUnit, StopAndDisableRampTheValve) {
  Harness h;
  h.hello(proto::SessionMode::kRealtime, 0);
  for (int k = 0; k < 10; ++k) h.tick(2.0);
  // Disabled: the output ramps to 0 V over ramp_s, cycle by cycle, while commands still come.
  double last = 2.0;
  for (int k = 0; k < 1000; ++k) {
    h.now += kPeriod;
    h.unit.on_time(h.now);
    const proto::Reading r = h.command(2.0, 0);  // enable clear: the 2 V is not obeyed
    ASSERT_EQ(r.sample.state, UnitState::kActive);
    ASSERT_LE(r.sample.valve_out_v, last + 1e-12);
    last = r.sample.valve_out_v;
  }
  const proto::Reading r = h.command(2.0, 0);
  EXPECT_EQ(r.sample.valve_out_v, 0.0);
  EXPECT_EQ(r.sample.status & proto::kStatusEnabled, 0);
  // Stop: the unit ramps and holds by itself, no watchdog involved.
  h.command(0.0, proto::kCmdStop);
  EXPECT_EQ(h.unit.state(), UnitState::kRampDown);
  h.unit.on_time(h.now + 3'000'000'000);
  EXPECT_EQ(h.unit.state(), UnitState::kSafeHold);
  bool watchdog = false;
  for (const auto& e : h.events()) watchdog |= e.type == UnitEventType::kWatchdogTripped;
  EXPECT_FALSE(watchdog);
}

}  // namespace
}  // namespace shakelab::io

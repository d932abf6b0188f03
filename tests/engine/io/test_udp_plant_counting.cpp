// UdpPlant's bookkeeping, exactly and without timing: the test is the unit. Before each
// advance() it queues (or withholds, damages, repeats) the reading that answers the cycle, so
// every cycle's outcome is decided by the script, not by the machine's scheduling. Checks the
// lab defaults as they are: a missed cycle reuses the last good reading once and flags it,
// max_missed = 5 in a row sets io_fault, after which only fresh readings carry numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "engine/io/udp_plant.hpp"

namespace shakelab::io {
namespace {

class ScriptedUnit {
 public:
  ScriptedUnit() : sock_(Endpoint::parse("127.0.0.1:0")) {}
  [[nodiscard]] std::uint16_t port() const { return sock_.local().port(); }

  /// Answers the next HELLO (accepted, 8 channels of 1 V) on a helper thread while `open`
  /// runs the plant's handshake.
  template <typename F>
  void handshake(F open) {
    std::thread t([this] {
      std::uint8_t buf[proto::kMaxDatagramBytes];
      for (;;) {
        if (!sock_.wait_readable(1'000'000'000)) return;
        const long n = sock_.receive(buf, &controller_);
        proto::Hello h;
        if (n <= 0 ||
            proto::decode({buf, static_cast<std::size_t>(n)}, h) != proto::DecodeError::kNone)
          continue;
        session_ = h.header.session_id;
        proto::HelloAck a;
        a.header.unit_id = 3;
        a.header.session_id = session_;
        a.channel_count = 8;
        a.capabilities = proto::kCapRealtime | proto::kCapLockstep;
        a.cycle_period_ns = h.cycle_period_ns;
        a.valve_limit_v = 10.0;
        a.sample = sample(1.0, proto::UnitState::kReady);
        std::uint8_t out[proto::kMaxDatagramBytes];
        (void)sock_.send_to({out, proto::encode(a, out)}, controller_);
        return;
      }
    });
    open();
    t.join();
  }

  static proto::Sample sample(double volts, proto::UnitState state = proto::UnitState::kActive) {
    proto::Sample s;
    s.state = state;
    s.channel_count = 8;
    for (int i = 0; i < 8; ++i) s.volts[i] = volts;
    return s;
  }

  /// Queues READING k with all channels at `volts`.
  void reading(std::uint64_t k, double volts, proto::UnitState state = proto::UnitState::kActive,
               std::uint32_t session = 0, bool corrupt = false, std::uint32_t over_range = 0) {
    proto::Reading r;
    r.header.unit_id = 3;
    r.header.session_id = session != 0 ? session : session_;
    r.header.seq = k;
    r.sample = sample(volts, state);
    r.sample.over_range = over_range;
    std::uint8_t out[proto::kMaxDatagramBytes];
    const std::size_t n = proto::encode(r, out);
    if (corrupt) out[30] ^= 1;
    (void)sock_.send_to({out, n}, controller_);
  }

  /// The next COMMAND the plant sent (seq 0 when none).
  proto::Command command() {
    std::uint8_t buf[proto::kMaxDatagramBytes];
    proto::Command c;
    for (long n; (n = sock_.receive(buf)) >= 0;) {
      if (proto::decode({buf, static_cast<std::size_t>(n)}, c) == proto::DecodeError::kNone)
        return c;
    }
    return {};
  }

 private:
  UdpSocket sock_;
  Endpoint controller_{};
  std::uint32_t session_ = 0;
};

struct UdpPlantCounting : ::testing::Test {
  UdpPlantCounting() {
    UdpPlantConfig c;
    c.unit = "127.0.0.1:" + std::to_string(unit.port());
    c.local = "127.0.0.1:0";
    c.channels = ChannelMap::from_sensors({});
    plant = std::make_unique<UdpPlant>(c);
    unit.handshake([&] { plant->connect(); });
  }
  // One cycle: k's answer queued (or not) by `script`, then advance().
  template <typename F>
  Measurements cycle(F script) {
    ++k;
    script(k);
    plant->write(0.5);
    plant->advance();
    last_cmd = unit.command();
    return plant->read();
  }
  Measurements fresh(double v = 1.0) {
    return cycle([&](std::uint64_t n) { unit.reading(n, v); });
  }
  Measurements missed() {
    return cycle([](std::uint64_t) {});
  }

  ScriptedUnit unit;
  std::unique_ptr<UdpPlant> plant;
  std::uint64_t k = 0;
  proto::Command last_cmd;
};

TEST_F(UdpPlantCounting, TheHandshakeSampleIsTheFirstReading) {
  const Measurements m = plant->read();
  EXPECT_EQ(m.x_m, 0.015);  // 1 V on the 0.015 m/V LVDT
  EXPECT_EQ(m.p1_pa, 4e6);
  EXPECT_EQ(m.stale_cycles, 0u);
  EXPECT_FALSE(m.io_fault);
  const LinkFigures l = plant->link_figures();
  EXPECT_TRUE(l.connected);
  EXPECT_EQ(l.unit_id, 3u);
  EXPECT_EQ(l.handshakes, 1u);
}

TEST_F(UdpPlantCounting, CommandsCarryTheCycleTheValveAndEnable) {
  fresh();
  EXPECT_EQ(last_cmd.header.seq, 1u);
  EXPECT_EQ(last_cmd.valve_v, 0.5);
  EXPECT_EQ(last_cmd.flags, proto::kCmdEnable);
  EXPECT_EQ(last_cmd.header.unit_id, 3u);
  plant->write(25.0);  // beyond the valve: saturated before it leaves
  plant->advance();
  EXPECT_EQ(unit.command().valve_v, 10.0);
  plant->write(std::nan(""));
  plant->advance();
  EXPECT_EQ(unit.command().valve_v, 0.0);
}

TEST_F(UdpPlantCounting, FourMissedInARowAreFlaggedReusesNotAFault) {
  fresh(2.0);
  for (std::uint32_t i = 1; i <= 4; ++i) {
    const Measurements m = missed();
    EXPECT_EQ(m.stale_cycles, i);
    EXPECT_EQ(m.x_m, 0.03) << "the last good reading, flagged";
    EXPECT_FALSE(m.io_fault);
  }
  const Measurements m = fresh(1.0);
  EXPECT_EQ(m.stale_cycles, 0u);
  EXPECT_EQ(m.x_m, 0.015);
  EXPECT_DOUBLE_EQ(m.t_s, 6e-4);  // time runs on whatever came
  const LinkFigures l = plant->link_figures();
  EXPECT_EQ(l.cycles, 6u);
  EXPECT_EQ(l.fresh, 2u);
  EXPECT_EQ(l.missed, 4u);
  EXPECT_EQ(l.lost(), 4u);
  EXPECT_EQ(l.longest_missed_burst, 4u);
  EXPECT_EQ(l.fault, LinkFault::kNone);
}

TEST_F(UdpPlantCounting, FiveMissedInARowSetIoFaultThenOnlyFreshReadingsCarryNumbers) {
  fresh();
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(missed().io_fault);
  Measurements m = missed();
  EXPECT_TRUE(m.io_fault);
  EXPECT_EQ(m.stale_cycles, 5u);
  EXPECT_TRUE(std::isnan(m.x_m));  // in fault, an old reading is never handed out again
  EXPECT_EQ(plant->link_figures().fault, LinkFault::kMissed);
  m = fresh(1.0);
  EXPECT_TRUE(m.io_fault);  // latched
  EXPECT_EQ(m.x_m, 0.015);  // but a fresh reading is real
  m = missed();
  EXPECT_TRUE(std::isnan(m.a_m_s2));
  // A new session clears it.
  unit.handshake([&] { plant->reset(); });
  k = 0;
  m = fresh();
  EXPECT_FALSE(m.io_fault);
  EXPECT_DOUBLE_EQ(m.t_s, 1e-4);
  EXPECT_EQ(last_cmd.header.seq, 1u);  // the new session counts from 1
  EXPECT_EQ(plant->link_figures().handshakes, 2u);
}

TEST_F(UdpPlantCounting, LateDuplicateCorruptAndForeignAreCountedApart) {
  fresh();
  missed();  // cycle 2's reading ...
  cycle([&](std::uint64_t n) {
    unit.reading(n - 1, 1.0);  // ... comes during cycle 3: late
    unit.reading(n, 1.0);
    unit.reading(n, 1.0);  // and cycle 3's twice
  });
  cycle([&](std::uint64_t n) { unit.reading(n, 1.0, proto::UnitState::kActive, 0, true); });
  cycle([&](std::uint64_t n) { unit.reading(n, 1.0, proto::UnitState::kActive, 12345); });
  const Measurements m = fresh();
  const LinkFigures l = plant->link_figures();
  EXPECT_EQ(l.late, 1u);
  EXPECT_EQ(l.duplicate, 1u);
  EXPECT_EQ(l.corrupt, 1u);
  EXPECT_EQ(l.rejected, 1u);
  EXPECT_EQ(l.missed, 3u);  // cycles 2, 4 and 5
  EXPECT_EQ(l.lost(), 2u);
  EXPECT_EQ(l.fresh, 3u);
  EXPECT_FALSE(m.io_fault);
}

TEST_F(UdpPlantCounting, AUnitThatIsNotFollowingCommandsIsAFaultAtOnce) {
  fresh();
  const Measurements m =
      cycle([&](std::uint64_t n) { unit.reading(n, 1.0, proto::UnitState::kSafeHold); });
  EXPECT_TRUE(m.io_fault);
  EXPECT_EQ(m.x_m, 0.015);  // what it measured is still true
  EXPECT_EQ(plant->link_figures().fault, LinkFault::kUnitState);
}

TEST_F(UdpPlantCounting, OverRangeFaultsTheChannel) {
  const Measurements m = cycle([&](std::uint64_t n) {
    unit.reading(n, 1.0, proto::UnitState::kActive, 0, false, 0b10);  // a, flagged by the unit
  });
  EXPECT_TRUE(std::isnan(m.a_m_s2));
  EXPECT_EQ(m.x_m, 0.015);
  EXPECT_FALSE(m.io_fault);  // a sensor matter: the sensor interlock names the channel
  EXPECT_EQ(plant->link_figures().over_range, 1u);
}

TEST_F(UdpPlantCounting, CloseAsksTheUnitToStop) {
  fresh();
  plant->close();
  const proto::Command c = unit.command();
  EXPECT_EQ(c.flags & proto::kCmdStop, proto::kCmdStop);
  EXPECT_FALSE(plant->link_figures().connected);
}

}  // namespace
}  // namespace shakelab::io

// Channel map and calibration: the simulator's gains as the default map, V <-> SI with the
// rounding bound the lockstep comparison relies on, over-range behaviour, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "engine/io/channel_map.hpp"

namespace shakelab::io {
namespace {

TEST(ChannelMap, DefaultIsTheSimulatorsSensors) {
  plant::SensorParams s;
  const ChannelMap map = ChannelMap::from_sensors(s);
  ASSERT_EQ(map.size(), 8u);
  EXPECT_NO_THROW(map.validate());
  EXPECT_EQ(map[0].quantity, Quantity::kDisplacement);
  EXPECT_EQ(map[0].gain_si_per_v, s.displacement_gain_m_v);
  EXPECT_EQ(map[1].gain_si_per_v, s.accel_gain_m_s2_v);
  EXPECT_EQ(map[2].gain_si_per_v, s.spool_gain_m_v);
  for (int i = 3; i < 7; ++i) EXPECT_EQ(map[i].gain_si_per_v, s.pressure_gain_pa_v);
  EXPECT_EQ(map[7].quantity, Quantity::kLoadCell);
  EXPECT_EQ(map[7].gain_si_per_v, 2e4);  // the simulator derives F_p: a channel still needs a gain
  s.force_gain_n_v = 5e3;
  EXPECT_EQ(ChannelMap::from_sensors(s)[7].gain_si_per_v, 5e3);
}

TEST(ChannelMap, RoundTripIsWithinTwoRoundings) {
  // v = fl((si - o)/g), si' = fl(o + fl(g v)): with o = 0, |si' - si| <= 2 u |si| (u = 2^-53),
  // i.e. at most one unit in the last place. This is the whole difference between a reading
  // over the wire and the simulator's own.
  ChannelMap map = ChannelMap::from_sensors({});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double u = std::ldexp(1.0, -53);
  int exact = 0, total = 0;
  for (int i = 0; i < 20000; ++i) {
    Measurements m;
    m.x_m = 0.14 * uni(rng);
    m.a_m_s2 = 90 * uni(rng);
    m.spool_m = 1.7e-3 * uni(rng);
    m.p1_pa = 14e6 + 13e6 * uni(rng);
    m.p2_pa = 14e6 + 13e6 * uni(rng);
    m.ps_pa = 28e6 + 1e4 * uni(rng);
    m.pr_pa = 1e4 * uni(rng);
    m.load_cell_n = 1.6e5 * uni(rng);
    double volts[8];
    ASSERT_EQ(map.to_volts(m, volts).over_range, 0u);
    Measurements back;
    ASSERT_EQ(map.to_si(volts, 0, back).over_range, 0u);
    for (auto [a, b] : {std::pair{m.x_m, back.x_m},
                        {m.a_m_s2, back.a_m_s2},
                        {m.spool_m, back.spool_m},
                        {m.p1_pa, back.p1_pa},
                        {m.p2_pa, back.p2_pa},
                        {m.ps_pa, back.ps_pa},
                        {m.pr_pa, back.pr_pa},
                        {m.load_cell_n, back.load_cell_n}}) {
      ASSERT_LE(std::abs(a - b), 2 * u * std::abs(a)) << a;
      exact += a == b;
      ++total;
    }
  }
  // Most come back bit for bit, not all: why the lockstep test states a bound.
  EXPECT_GT(exact, total / 2);
  EXPECT_LT(exact, total);
}

TEST(ChannelMap, OffsetsAndSpareChannels) {
  ChannelMap map = ChannelMap::from_sensors({});
  ChannelCalibration spare;
  spare.quantity = Quantity::kNone;
  map.add(spare);
  ChannelMap shifted;
  for (std::size_t i = 0; i < map.size(); ++i) {
    ChannelCalibration c = map[i];
    if (c.quantity == Quantity::kPs) c.offset_si = 1e6;  // a transducer reading 1 MPa at 0 V
    shifted.add(c);
  }
  ASSERT_NO_THROW(shifted.validate());
  double volts[9] = {0, 0, 0, 0, 0, 2.0, 0, 0, 123.0};  // the spare may read anything
  Measurements m;
  const ConversionFlags f = shifted.to_si(volts, 0, m);
  EXPECT_EQ(m.ps_pa, 1e6 + 2.0 * 4e6);
  EXPECT_EQ(f.over_range, 1u << 8);  // the spare is out of its range, and only counted
}

TEST(ChannelMap, OverRangeFaultsOrClamps) {
  ChannelMap map;
  for (ChannelCalibration c : {ChannelCalibration{Quantity::kDisplacement, 0.015},
                               ChannelCalibration{Quantity::kAcceleration, 9.81}}) {
    map.add(c);
  }
  ChannelCalibration clamp{Quantity::kSpool, 1.8e-4};
  clamp.over_range = OverRange::kClamp;
  map.add(clamp);
  const double volts[3] = {10.5, 1.0, 11.0};
  Measurements m;
  ConversionFlags f = map.to_si(volts, 0, m);
  EXPECT_TRUE(std::isnan(m.x_m));  // fault: the sensor interlock will name x
  EXPECT_EQ(m.a_m_s2, 9.81);
  EXPECT_EQ(m.spool_m, 1.8e-4 * 10.24);  // clamp: the ADC's edge
  EXPECT_EQ(f.over_range, 0b101u);
  // The unit's own over-range flag counts even inside the controller's range.
  const double ok[3] = {1.0, 1.0, 1.0};
  f = map.to_si(ok, 0b010, m);
  EXPECT_TRUE(std::isnan(m.a_m_s2));
  EXPECT_EQ(f.over_range, 0b010u);
  // A non-finite reading is never clamped into a number.
  const double bad[3] = {0.0, 0.0, std::numeric_limits<double>::quiet_NaN()};
  (void)map.to_si(bad, 0, m);
  EXPECT_TRUE(std::isnan(m.spool_m));
}

TEST(ChannelMap, EmulatorAdcClampsAndFlags) {
  const ChannelMap map = ChannelMap::from_sensors({});
  Measurements m;
  m.x_m = 0.2;  // 13.3 V on a 0.015 m/V LVDT: beyond the 10.24 V ADC
  double volts[8];
  const ConversionFlags f = map.to_volts(m, volts);
  EXPECT_EQ(volts[0], 10.24);
  EXPECT_EQ(f.over_range, 1u);
}

TEST(ChannelMap, ValidationNamesTheChannel) {
  auto expect_error = [](const ChannelMap& m, const std::string& needle) {
    try {
      m.validate();
      ADD_FAILURE() << "accepted, expected: " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(ChannelMap{}, "empty");
  ChannelMap base = ChannelMap::from_sensors({});
  ChannelMap dup = base;
  dup.add({Quantity::kAcceleration, 9.81});
  expect_error(dup, "channels[8]: quantity \"a\" is already channel 1");
  ChannelMap missing;
  for (std::size_t i = 0; i + 1 < base.size(); ++i) missing.add(base[i]);
  expect_error(missing, "\"load_cell\"");
  ChannelMap zero;
  for (std::size_t i = 0; i < base.size(); ++i) {
    ChannelCalibration c = base[i];
    if (i == 4) c.gain_si_per_v = 0.0;
    if (i == 5) c.min_v = c.max_v;
    zero.add(c);
  }
  expect_error(zero, "channels[4]: gain_si_per_v");
  ChannelMap full;
  for (std::size_t i = 0; i < ChannelMap::kMaxChannels; ++i) full.add({});
  EXPECT_THROW(full.add({}), std::invalid_argument);
}

TEST(ChannelMap, Names) {
  Quantity q;
  for (const char* n : {"none", "x", "a", "spool", "p1", "p2", "ps", "pr", "load_cell"}) {
    ASSERT_TRUE(parse_quantity(n, q)) << n;
    EXPECT_STREQ(to_string(q), n);
  }
  EXPECT_FALSE(parse_quantity("X", q));
  OverRange o;
  EXPECT_TRUE(parse_over_range("clamp", o));
  EXPECT_EQ(o, OverRange::kClamp);
  EXPECT_FALSE(parse_over_range("ignore", o));
}

}  // namespace
}  // namespace shakelab::io

// The checker in isolation: each limit at its boundary, and the validation of limits.
#include "engine/rt/interlocks.hpp"

#include <gtest/gtest.h>

#include <iterator>
#include <utility>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace shakelab::rt {
namespace {

constexpr double kDt = 1e-4;

io::Measurements at_rest() {
  io::Measurements m;
  m.p1_pa = m.p2_pa = 14e6;
  m.ps_pa = 28e6;
  return m;
}

InterlockLimits limits() {
  InterlockLimits l;
  l.frozen_cycles = 0;
  return l;
}

TEST(InterlockChecker, QuietTableDoesNotTrip) {
  InterlockChecker c(10000);
  ASSERT_TRUE(c.arm(limits(), kDt));
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(c.check(at_rest(), {}).tripped());
}

TEST(InterlockChecker, StrokeVelocityAndPressureTripJustBeyondTheirLimits) {
  InterlockChecker c(10000);
  const InterlockLimits l = limits();
  c.arm(l, kDt);
  io::Measurements m = at_rest();
  m.x_m = -l.stroke_limit_m;
  EXPECT_FALSE(c.check(m, {}).tripped()) << "at the limit is still inside";
  m.x_m = -l.stroke_limit_m * 1.001;
  Trip t = c.check(m, {});
  EXPECT_EQ(t.reason, TripReason::kStroke);
  EXPECT_DOUBLE_EQ(t.value, m.x_m);
  EXPECT_DOUBLE_EQ(t.limit, l.stroke_limit_m);

  // Velocity: checked with a limit low enough that the braking curve (below) allows it.
  InterlockLimits lv = l;
  lv.velocity_limit_m_s = 0.5;
  c.arm(lv, kDt);
  InterlockInputs in;
  in.velocity_m_s = 1.001 * lv.velocity_limit_m_s;
  EXPECT_EQ(c.check(at_rest(), in).reason, TripReason::kVelocity);
  in.velocity_m_s = 0.999 * lv.velocity_limit_m_s;
  EXPECT_FALSE(c.check(at_rest(), in).tripped());
  c.arm(l, kDt);

  m = at_rest();
  m.p2_pa = l.pressure_max_pa + 1.0;
  t = c.check(m, {});
  EXPECT_EQ(t.reason, TripReason::kPressure);
  EXPECT_EQ(t.channel, SensorChannel::kP2);
  m = at_rest();
  m.p1_pa = l.pressure_min_pa - 1.0;
  t = c.check(m, {});
  EXPECT_EQ(t.reason, TripReason::kPressure);
  EXPECT_DOUBLE_EQ(t.limit, l.pressure_min_pa);
}

TEST(InterlockChecker, StrokeTripsWhereAStopAtHalfTheLimitWouldEndBeyondIt) {
  // Braking curve: x + sign(v) D(|v|, A/2, J), D(A) = (v/2)(v/A + pi A/(2J)).
  InterlockChecker c(10000);
  const InterlockLimits l = limits();
  c.arm(l, kDt);
  const double a = 0.5 * l.stop_accel_limit_m_s2, j = l.stop_jerk_m_s3;
  auto d = [&](double v) { return 0.5 * v * (v / a + 3.14159265358979 * a / (2 * j)); };
  io::Measurements m = at_rest();
  InterlockInputs in;
  in.velocity_m_s = 0.5;  // D = 52 mm
  m.x_m = l.stroke_limit_m - d(0.5) - 1e-4;
  EXPECT_FALSE(c.check(m, in).tripped());
  m.x_m = l.stroke_limit_m - d(0.5) + 1e-4;
  const Trip t = c.check(m, in);
  EXPECT_EQ(t.reason, TripReason::kStroke);
  EXPECT_NEAR(t.value, l.stroke_limit_m + 1e-4, 1e-12) << "where it would stop";
  EXPECT_DOUBLE_EQ(t.limit, l.stroke_limit_m);
  // Moving back towards centre from the same place: no trip.
  in.velocity_m_s = -0.5;
  EXPECT_FALSE(c.check(m, in).tripped());
  // And on the other side, mirrored.
  m.x_m = -m.x_m;
  EXPECT_EQ(c.check(m, in).reason, TripReason::kStroke);
}

TEST(InterlockChecker, FrozenCheckOffWhenTheSimulationIsNoiseFree) {
  InterlockLimits l = limits();
  l.frozen_cycles = 10;
  InterlockChecker c(100);
  ASSERT_TRUE(c.arm(l, kDt, /*frozen_applies=*/false));
  InterlockInputs in;
  in.drive_active = true;
  // A tiny reference on a noise-free plant: readings bit-identical for ever.
  for (int i = 0; i < 1000; ++i) ASSERT_FALSE(c.check(at_rest(), in).tripped()) << i;
  ASSERT_TRUE(c.arm(l, kDt, /*frozen_applies=*/true));
  Trip t;
  for (int i = 0; i < 20 && !t.tripped(); ++i) t = c.check(at_rest(), in);
  EXPECT_EQ(t.reason, TripReason::kSensor);
}

TEST(InterlockChecker, SaturationTripsOnTheFirstCycleLongerThanTheLimit) {
  InterlockChecker c(10000);
  InterlockLimits l = limits();
  l.saturation_time_s = 0.01;  // 100 cycles
  c.arm(l, kDt);
  InterlockInputs in;
  in.u_v = -l.valve_limit_v;
  for (int i = 0; i < 100; ++i) ASSERT_FALSE(c.check(at_rest(), in).tripped()) << i;
  const Trip t = c.check(at_rest(), in);
  EXPECT_EQ(t.reason, TripReason::kSaturation);
  EXPECT_NEAR(t.value, 0.0101, 1e-12);
  // One unsaturated cycle restarts the count.
  c.arm(l, kDt);
  for (int i = 0; i < 99; ++i) (void)c.check(at_rest(), in);
  in.u_v = 9.9;
  (void)c.check(at_rest(), in);
  in.u_v = 10.0;
  for (int i = 0; i < 100; ++i) ASSERT_FALSE(c.check(at_rest(), in).tripped()) << i;
}

TEST(InterlockChecker, RmsErrorOverTheSlidingWindow) {
  InterlockChecker c(10000);
  InterlockLimits l = limits();
  l.rms_window_s = 0.1;  // 1000 samples
  l.rms_abort_m_s2 = 1.0;
  c.arm(l, kDt);
  InterlockInputs in;
  in.tracking = true;
  in.a_ref_m_s2 = 2.0;  // error 2 against a = 0: the sum passes 1000*1^2 after 250 samples
  io::Measurements m = at_rest();
  int n = 0;
  while (!c.check(m, in).tripped() && n < 2000) ++n;
  EXPECT_EQ(n, 250);
  EXPECT_NEAR(c.rms_error_m_s2(), std::sqrt(251.0 * 4.0 / 1000.0), 1e-12);

  // A steady error of 0.9 never trips, however long, and the window's RMS equals it.
  c.arm(l, kDt);
  in.a_ref_m_s2 = 0.9;
  for (int i = 0; i < 5000; ++i) ASSERT_FALSE(c.check(m, in).tripped());
  EXPECT_NEAR(c.rms_error_m_s2(), 0.9, 1e-12);
  // Not tracking (settle phases): the error is not checked.
  in.a_ref_m_s2 = 100.0;
  in.tracking = false;
  EXPECT_FALSE(c.check(m, in).tripped());
}

TEST(InterlockChecker, NonFiniteMeasurementIsASensorTrip) {
  InterlockChecker c(100);
  c.arm(limits(), kDt);
  io::Measurements m = at_rest();
  m.spool_m = std::numeric_limits<double>::infinity();
  Trip t = c.check(m, {});
  EXPECT_EQ(t.reason, TripReason::kSensor);
  EXPECT_EQ(t.channel, SensorChannel::kSpool);
  m = at_rest();
  m.a_m_s2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.check(m, {}).channel, SensorChannel::kAcceleration);
}

// unusable() tests every channel at once (one sum of x - x) before it scans in order: every
// channel, every kind of non-finite value, and the first one in the scan's order when several.
TEST(InterlockChecker, EveryNonFiniteChannelIsNamedInScanOrder) {
  const std::pair<double io::Measurements::*, SensorChannel> order[] = {
      {&io::Measurements::x_m, SensorChannel::kDisplacement},
      {&io::Measurements::a_m_s2, SensorChannel::kAcceleration},
      {&io::Measurements::spool_m, SensorChannel::kSpool},
      {&io::Measurements::p1_pa, SensorChannel::kP1},
      {&io::Measurements::p2_pa, SensorChannel::kP2},
      {&io::Measurements::ps_pa, SensorChannel::kPs},
      {&io::Measurements::pr_pa, SensorChannel::kPr},
      {&io::Measurements::load_cell_n, SensorChannel::kLoadCell},
      {&io::Measurements::valve_cmd_v, SensorChannel::kValveCmd}};
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  EXPECT_FALSE(InterlockChecker::unusable(at_rest()).tripped());
  io::Measurements big = at_rest();
  for (const auto& [field, channel] : order) big.*field = -std::numeric_limits<double>::max();
  EXPECT_FALSE(InterlockChecker::unusable(big).tripped()) << "finite, however large";
  for (std::size_t i = 0; i < std::size(order); ++i) {
    for (double v : bad) {
      io::Measurements m = at_rest();
      m.*order[i].first = v;
      Trip t = InterlockChecker::unusable(m);
      EXPECT_EQ(t.reason, TripReason::kSensor);
      EXPECT_EQ(t.channel, order[i].second) << i << " " << v;
      EXPECT_EQ(InterlockChecker::non_finite(m).channel, order[i].second);
      // A later channel failing too does not change which is named.
      if (i + 1 < std::size(order)) m.*order[i + 1].first = v;
      EXPECT_EQ(InterlockChecker::unusable(m).channel, order[i].second);
      // A failed link comes before any sensor.
      m.io_fault = true;
      EXPECT_EQ(InterlockChecker::unusable(m).reason, TripReason::kIo);
    }
  }
}

TEST(InterlockChecker, FrozenSignalTripsOnlyWhileTheDriveIsActive) {
  InterlockChecker c(100);
  InterlockLimits l = limits();
  l.frozen_cycles = 50;
  c.arm(l, kDt);
  io::Measurements m = at_rest();
  InterlockInputs in;
  in.drive_active = false;
  for (int i = 0; i < 500; ++i) ASSERT_FALSE(c.check(m, in).tripped()) << "drive idle";
  in.drive_active = true;
  int n = 0;
  Trip t;
  while (!(t = c.check(m, in)).tripped() && n < 1000) {
    m.a_m_s2 = 1e-3 * n;  // a moves, x stays bit-identical
    ++n;
  }
  EXPECT_EQ(t.reason, TripReason::kSensor);
  EXPECT_EQ(t.channel, SensorChannel::kDisplacement);
  EXPECT_EQ(n, 49) << "50 identical readings: the first plus 49 repeats";
}

TEST(InterlockChecker, DeadlineTripsBeyondTheConfiguredStreak) {
  InterlockChecker c(100);
  InterlockLimits l = limits();
  l.deadline_miss_cycles = 10;
  c.arm(l, kDt);
  InterlockInputs in;
  in.overrun_streak = 10;
  EXPECT_FALSE(c.check(at_rest(), in).tripped());
  in.overrun_streak = 11;
  EXPECT_EQ(c.check(at_rest(), in).reason, TripReason::kDeadline);
}

TEST(InterlockChecker, WindowLargerThanPreallocatedIsRefused) {
  InterlockChecker c(100);
  InterlockLimits l = limits();
  l.rms_abort_m_s2 = 1.0;
  l.rms_window_s = 0.5;  // 5000 samples > 100
  EXPECT_FALSE(c.arm(l, kDt));
}

TEST(InterlockLimits, ValidationNamesTheOffendingValue) {
  InterlockLimits l;
  EXPECT_NO_THROW(l.validate(0.1502, kDt));
  l.stroke_limit_m = 0.16;
  try {
    l.validate(0.1502, kDt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.16"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.1502"), std::string::npos) << e.what();
  }
  l = InterlockLimits{};
  l.pressure_min_pa = 4e7;
  EXPECT_THROW(l.validate(0.1502, kDt), std::invalid_argument);
  l = InterlockLimits{};
  l.velocity_limit_m_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(l.validate(0.1502, kDt), std::invalid_argument);
  l = InterlockLimits{};
  l.frozen_cycles = 1;
  EXPECT_THROW(l.validate(0.1502, kDt), std::invalid_argument);
  // The stop's limits: ordered, and a hard bound beyond the stroke limit.
  l = InterlockLimits{};
  l.stop_accel_min_m_s2 = 6.0;
  EXPECT_THROW(l.validate(0.1502, kDt), std::invalid_argument);
  l = InterlockLimits{};
  l.stop_accel_max_m_s2 = 4.0;
  EXPECT_THROW(l.validate(0.1502, kDt), std::invalid_argument);
  l = InterlockLimits{};
  l.stop_jerk_max_m_s3 = 100.0;
  EXPECT_THROW(l.validate(0.1502, kDt), std::invalid_argument);
  l = InterlockLimits{};
  l.stop_margin_m = 0.0105;
  try {
    l.validate(0.1502, kDt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stop_margin_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace shakelab::rt

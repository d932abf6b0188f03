// One name table per enum (engine/enum_tables.hpp): every table of the engine names each value
// 0..N-1 once with a distinct name, up to its last enumerator (checked at compile time where the
// tables are), every name reads back to its value and to_string gives it,
// strings naming no value are refused, and the names are the stable ones archives and clients
// already hold.
#include <gtest/gtest.h>

#include "engine/enum_tables.hpp"
#include "engine/io/io_enum_tables.hpp"
#include "enum_table_checks.hpp"

namespace shakelab {
namespace {

// engine/enum_tables.hpp checks every table at compile time (complete, in order, distinct).
// enum_name is what the loop's own code may call: constant-evaluable, no allocation.
static_assert(std::string_view(enum_name(rt::TripReason::kRmsError)) == "rms_error");

TEST(EnumNames, EveryTableRoundTripsExactly) {
  using enum_checks::expect_exact_round_trip;
  expect_exact_round_trip<rt::TripReason>();
  expect_exact_round_trip<rt::SensorChannel>();
  expect_exact_round_trip<rt::JobKind>();
  expect_exact_round_trip<rt::JobStatus>();
  expect_exact_round_trip<rt::StopMode>();
  expect_exact_round_trip<rt::LoopState>();
  expect_exact_round_trip<rt::Pacing>();
  expect_exact_round_trip<rt::StopActuation>();
  expect_exact_round_trip<rt::StopFit>();
  expect_exact_round_trip<rt::CyclePhase>();
  expect_exact_round_trip<rt::LoopEventType>();
  expect_exact_round_trip<sysid::Estimator>();
  expect_exact_round_trip<sysid::ExcitationKind>();
  expect_exact_round_trip<control::ControllerKind>();
  expect_exact_round_trip<control::Variant>();
  expect_exact_round_trip<signal::Baseline>();
  // rt's to_string (defined out of line, RT-safe) is the table's name for every value.
  for (const auto& n : rt::kTripReasonNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kSensorChannelNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kJobKindNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kJobStatusNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kStopModeNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kLoopStateNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kPacingNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kStopActuationNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kStopFitNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kCyclePhaseNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  for (const auto& n : rt::kLoopEventTypeNames) EXPECT_STREQ(rt::to_string(n.value), n.name);
  EXPECT_STREQ(rt::to_string(static_cast<rt::TripReason>(200)), "unknown");
}

// The names archives, clients and Prometheus queries already hold: a renamed value would break
// them, so they are spelled here once more on purpose.
TEST(EnumNames, StableNames) {
  EXPECT_STREQ(rt::to_string(rt::TripReason::kRmsError), "rms_error");
  EXPECT_STREQ(rt::to_string(rt::SensorChannel::kDisplacement), "x");
  EXPECT_STREQ(rt::to_string(rt::SensorChannel::kLoadCell), "load_cell");
  EXPECT_STREQ(rt::to_string(rt::JobKind::kIdentification), "identification");
  EXPECT_STREQ(rt::to_string(rt::JobStatus::kCompleted), "completed");
  EXPECT_STREQ(rt::to_string(rt::StopMode::kDriveCut), "drive_cut");
  EXPECT_STREQ(rt::to_string(rt::LoopState::kFading), "fading");
  EXPECT_STREQ(rt::to_string(rt::Pacing::kRealtime), "realtime");
  EXPECT_STREQ(rt::to_string(rt::StopActuation::kForceRate), "force_rate");
  EXPECT_STREQ(rt::to_string(rt::StopFit::kAboveLimit), "above_limit");
  EXPECT_STREQ(rt::to_string(rt::CyclePhase::kSensorNull), "sensor_null");
  EXPECT_STREQ(rt::to_string(rt::LoopEventType::kJobFinished), "job_finished");
  EXPECT_STREQ(enum_name(sysid::Estimator::kHv), "hv");
  EXPECT_STREQ(enum_name(sysid::ExcitationKind::kShaped), "shaped");
  EXPECT_STREQ(enum_name(control::ControllerKind::kFlTvc), "fl_tvc");
  EXPECT_STREQ(enum_name(control::Variant::kImproved), "improved");
  EXPECT_STREQ(enum_name(signal::Baseline::kQuadratic), "quadratic");
}

// The I/O link's tables (engine/io/io_enum_tables.hpp): config names, /table and /metrics'
// link fault, the protocol's and the unit's names; io's to_string and parsers read them.
TEST(EnumNames, TheIoTablesRoundTripAndServeToStringAndTheParsers) {
  using enum_checks::expect_exact_round_trip;
  expect_exact_round_trip<io::Quantity>();
  expect_exact_round_trip<io::OverRange>();
  expect_exact_round_trip<io::LinkFault>();
  expect_exact_round_trip<io::UnitEventType>();
  expect_exact_round_trip<io::proto::DecodeError>();
  expect_exact_round_trip<io::proto::HelloResult>();
  expect_exact_round_trip<io::proto::UnitState>();
  for (const auto& n : io::kQuantityNames) {
    EXPECT_STREQ(io::to_string(n.value), n.name);
    io::Quantity q = io::Quantity::kNone;
    EXPECT_TRUE(io::parse_quantity(n.name, q));
    EXPECT_EQ(q, n.value);
  }
  for (const auto& n : io::kOverRangeNames) {
    EXPECT_STREQ(io::to_string(n.value), n.name);
    io::OverRange o =
        n.value == io::OverRange::kFault ? io::OverRange::kClamp : io::OverRange::kFault;
    EXPECT_TRUE(io::parse_over_range(n.name, o));
    EXPECT_EQ(o, n.value);
  }
  io::Quantity untouched = io::Quantity::kP1;
  EXPECT_FALSE(io::parse_quantity("X", untouched));
  EXPECT_EQ(untouched, io::Quantity::kP1);
  for (const auto& n : io::kLinkFaultNames) EXPECT_STREQ(io::to_string(n.value), n.name);
  for (const auto& n : io::kUnitEventTypeNames) EXPECT_STREQ(io::to_string(n.value), n.name);
  for (const auto& n : io::proto::kDecodeErrorNames)
    EXPECT_STREQ(io::proto::to_string(n.value), n.name);
  for (const auto& n : io::proto::kHelloResultNames)
    EXPECT_STREQ(io::proto::to_string(n.value), n.name);
  for (const auto& n : io::proto::kUnitStateNames)
    EXPECT_STREQ(io::proto::to_string(n.value), n.name);
  // The names configs, logs and dashboards already hold.
  EXPECT_STREQ(io::to_string(io::Quantity::kLoadCell), "load_cell");
  EXPECT_STREQ(io::to_string(io::OverRange::kClamp), "clamp");
  EXPECT_STREQ(io::to_string(io::LinkFault::kNotConnected), "not_connected");
  EXPECT_STREQ(io::to_string(io::UnitEventType::kWatchdogTripped), "watchdog_tripped");
  EXPECT_STREQ(io::proto::to_string(io::proto::DecodeError::kBadCrc), "bad_crc");
  EXPECT_STREQ(io::proto::to_string(io::proto::HelloResult::kBusy), "busy with another session");
  EXPECT_STREQ(io::proto::to_string(io::proto::UnitState::kSafeHold), "safe_hold");
}

}  // namespace
}  // namespace shakelab

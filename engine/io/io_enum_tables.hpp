#pragma once
/// @file The name tables of the I/O link's enums (engine/enum_names.hpp; the loop's, the
/// identification's and the controller's are in engine/enum_tables.hpp): the channel map's
/// config names, the link's fault names in /table and /metrics, the protocol's decode errors,
/// handshake results and unit states, and the I/O unit's event names in its log. Each enum has
/// exactly one table, here; its to_string and every parser read it. They are kept apart from
/// engine/enum_tables.hpp so that the loop's includers do not see the protocol. Including this
/// header checks every table at compile time. Header only, no allocation: RT-safe.
#include "engine/enum_names.hpp"
#include "engine/io/channel_map.hpp"
#include "engine/io/io_protocol.hpp"
#include "engine/io/io_unit.hpp"
#include "engine/io/link_figures.hpp"

namespace shakelab::io {

inline constexpr EnumNames<Quantity, 9> kQuantityNames{{{Quantity::kNone, "none"},
                                                        {Quantity::kDisplacement, "x"},
                                                        {Quantity::kAcceleration, "a"},
                                                        {Quantity::kSpool, "spool"},
                                                        {Quantity::kP1, "p1"},
                                                        {Quantity::kP2, "p2"},
                                                        {Quantity::kPs, "ps"},
                                                        {Quantity::kPr, "pr"},
                                                        {Quantity::kLoadCell, "load_cell"}}};
constexpr const auto& enum_names(Quantity) noexcept { return kQuantityNames; }

inline constexpr EnumNames<OverRange, 2> kOverRangeNames{
    {{OverRange::kFault, "fault"}, {OverRange::kClamp, "clamp"}}};
constexpr const auto& enum_names(OverRange) noexcept { return kOverRangeNames; }

inline constexpr EnumNames<LinkFault, 5> kLinkFaultNames{
    {{LinkFault::kNone, "none"},
     {LinkFault::kNotConnected, "not_connected"},
     {LinkFault::kMissed, "missed"},
     {LinkFault::kUnitState, "unit_state"},
     {LinkFault::kLinkLost, "link_lost"}}};
constexpr const auto& enum_names(LinkFault) noexcept { return kLinkFaultNames; }

inline constexpr EnumNames<UnitEventType, 7> kUnitEventTypeNames{
    {{UnitEventType::kSessionOpened, "session_opened"},
     {UnitEventType::kSessionRefused, "session_refused"},
     {UnitEventType::kWatchdogTripped, "watchdog_tripped"},
     {UnitEventType::kLockstepTimeout, "lockstep_timeout"},
     {UnitEventType::kStopRequested, "stop_requested"},
     {UnitEventType::kValveAtZero, "valve_at_zero"},
     {UnitEventType::kTableAtRest, "table_at_rest"}}};
constexpr const auto& enum_names(UnitEventType) noexcept { return kUnitEventTypeNames; }

}  // namespace shakelab::io

namespace shakelab::io::proto {

inline constexpr EnumNames<DecodeError, 9> kDecodeErrorNames{
    {{DecodeError::kNone, "none"},
     {DecodeError::kTooShort, "too_short"},
     {DecodeError::kBadCrc, "bad_crc"},
     {DecodeError::kBadMagic, "bad_magic"},
     {DecodeError::kVersion, "version"},
     {DecodeError::kUnknownType, "unknown_type"},
     {DecodeError::kWrongType, "wrong_type"},
     {DecodeError::kBadLength, "bad_length"},
     {DecodeError::kBadField, "bad_field"}}};
constexpr const auto& enum_names(DecodeError) noexcept { return kDecodeErrorNames; }

// A refused handshake's reason as the controller's error message gives it, in words.
inline constexpr EnumNames<HelloResult, 7> kHelloResultNames{
    {{HelloResult::kAccepted, "accepted"},
     {HelloResult::kVersionMismatch, "version mismatch"},
     {HelloResult::kChannelMismatch, "channel count mismatch"},
     {HelloResult::kPeriodMismatch, "cycle period mismatch"},
     {HelloResult::kModeUnsupported, "session mode unsupported"},
     {HelloResult::kBusy, "busy with another session"},
     {HelloResult::kUnitIdMismatch, "unit id mismatch"}}};
constexpr const auto& enum_names(HelloResult) noexcept { return kHelloResultNames; }

inline constexpr EnumNames<UnitState, 5> kUnitStateNames{{{UnitState::kIdle, "idle"},
                                                          {UnitState::kReady, "ready"},
                                                          {UnitState::kActive, "active"},
                                                          {UnitState::kRampDown, "ramp_down"},
                                                          {UnitState::kSafeHold, "safe_hold"}}};
constexpr const auto& enum_names(UnitState) noexcept { return kUnitStateNames; }

}  // namespace shakelab::io::proto

namespace shakelab {

// Every table names each value 0..N-1 once, in order, with distinct names, up to the enum's
// last enumerator (enum_names.hpp; the protocol's HelloResult and UnitState are wire codes
// that start at 0).
static_assert(enum_table_complete_to(io::Quantity::kLoadCell));
static_assert(enum_table_complete_to(io::OverRange::kClamp));
static_assert(enum_table_complete_to(io::LinkFault::kLinkLost));
static_assert(enum_table_complete_to(io::UnitEventType::kTableAtRest));
static_assert(enum_table_complete_to(io::proto::DecodeError::kBadField));
static_assert(enum_table_complete_to(io::proto::HelloResult::kUnitIdMismatch));
static_assert(enum_table_complete_to(io::proto::UnitState::kSafeHold));

}  // namespace shakelab

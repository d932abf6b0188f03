#pragma once
/// @file The name tables of the engine's enums that leave it (engine/enum_names.hpp): the
/// stable lower-case names archives, clients, logs and Prometheus labels hold. Each enum has
/// exactly one table, here; its to_string, the API's JSON and every parser read it. They sit in
/// one file, not next to each declaration, so that the 10 kHz loop's widely included headers
/// stay as they are and a name is looked up where it is needed. Including this header checks
/// every table at compile time (each value once, in order, distinct names). Header only, no
/// allocation: enum_name() is RT-safe.
#include "engine/control/controller_config.hpp"
#include "engine/enum_names.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/job.hpp"
#include "engine/rt/loop.hpp"
#include "engine/rt/pacing.hpp"
#include "engine/rt/stop_controller.hpp"
#include "engine/rt/stop_planner.hpp"
#include "engine/rt/telemetry.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::rt {

inline constexpr EnumNames<TripReason, 10> kTripReasonNames{
    {{TripReason::kNone, "none"},
     {TripReason::kStroke, "stroke"},
     {TripReason::kVelocity, "velocity"},
     {TripReason::kPressure, "pressure"},
     {TripReason::kSaturation, "saturation"},
     {TripReason::kRmsError, "rms_error"},
     {TripReason::kSensor, "sensor"},
     {TripReason::kDeadline, "deadline"},
     {TripReason::kOperator, "operator"},
     {TripReason::kIo, "io"}}};
constexpr const auto& enum_names(TripReason) noexcept { return kTripReasonNames; }

inline constexpr EnumNames<SensorChannel, 10> kSensorChannelNames{
    {{SensorChannel::kNone, "none"},
     {SensorChannel::kDisplacement, "x"},
     {SensorChannel::kAcceleration, "a"},
     {SensorChannel::kSpool, "spool"},
     {SensorChannel::kP1, "p1"},
     {SensorChannel::kP2, "p2"},
     {SensorChannel::kPs, "ps"},
     {SensorChannel::kPr, "pr"},
     {SensorChannel::kLoadCell, "load_cell"},
     {SensorChannel::kValveCmd, "valve_cmd"}}};
constexpr const auto& enum_names(SensorChannel) noexcept { return kSensorChannelNames; }

inline constexpr EnumNames<JobKind, 2> kJobKindNames{
    {{JobKind::kIdentification, "identification"}, {JobKind::kRun, "run"}}};
constexpr const auto& enum_names(JobKind) noexcept { return kJobKindNames; }

inline constexpr EnumNames<JobStatus, 5> kJobStatusNames{{{JobStatus::kPending, "pending"},
                                                          {JobStatus::kCompleted, "completed"},
                                                          {JobStatus::kAborted, "aborted"},
                                                          {JobStatus::kFailed, "failed"},
                                                          {JobStatus::kRefused, "refused"}}};
constexpr const auto& enum_names(JobStatus) noexcept { return kJobStatusNames; }

inline constexpr EnumNames<StopMode, 5> kStopModeNames{
    {{StopMode::kWithReference, "with_reference"},
     {StopMode::kDriveCut, "drive_cut"},
     {StopMode::kNoAcceleration, "no_acceleration"},
     {StopMode::kNoPosition, "no_position"},
     {StopMode::kNull, "null"}}};
constexpr const auto& enum_names(StopMode) noexcept { return kStopModeNames; }

inline constexpr EnumNames<LoopState, 4> kLoopStateNames{{{LoopState::kIdle, "idle"},
                                                          {LoopState::kRunning, "running"},
                                                          {LoopState::kFading, "fading"},
                                                          {LoopState::kFault, "fault"}}};
constexpr const auto& enum_names(LoopState) noexcept { return kLoopStateNames; }

inline constexpr EnumNames<Pacing, 2> kPacingNames{
    {{Pacing::kFast, "fast"}, {Pacing::kRealtime, "realtime"}}};
constexpr const auto& enum_names(Pacing) noexcept { return kPacingNames; }

inline constexpr EnumNames<StopActuation, 2> kStopActuationNames{
    {{StopActuation::kForceRate, "force_rate"}, {StopActuation::kValve, "valve"}}};
constexpr const auto& enum_names(StopActuation) noexcept { return kStopActuationNames; }

inline constexpr EnumNames<StopFit, 6> kStopFitNames{{{StopFit::kPreferred, "preferred"},
                                                      {StopFit::kHard, "hard"},
                                                      {StopFit::kJerkRaised, "jerk_raised"},
                                                      {StopFit::kAboveLimit, "above_limit"},
                                                      {StopFit::kCannotFit, "cannot_fit"},
                                                      {StopFit::kPositionBlind, "position_blind"}}};
constexpr const auto& enum_names(StopFit) noexcept { return kStopFitNames; }

inline constexpr EnumNames<CyclePhase, 6> kCyclePhaseNames{
    {{CyclePhase::kIdle, "idle"},
     {CyclePhase::kTracking, "tracking"},
     {CyclePhase::kStopping, "stopping"},
     {CyclePhase::kCentering, "centering"},
     {CyclePhase::kSensorNull, "sensor_null"},
     {CyclePhase::kDone, "done"}}};
constexpr const auto& enum_names(CyclePhase) noexcept { return kCyclePhaseNames; }

inline constexpr EnumNames<LoopEventType, 6> kLoopEventTypeNames{
    {{LoopEventType::kJobStarted, "job_started"},
     {LoopEventType::kJobFinished, "job_finished"},
     {LoopEventType::kInterlockTrip, "interlock_trip"},
     {LoopEventType::kStartRefused, "start_refused"},
     {LoopEventType::kFaultCleared, "fault_cleared"},
     {LoopEventType::kResetRefused, "reset_refused"}}};
constexpr const auto& enum_names(LoopEventType) noexcept { return kLoopEventTypeNames; }

}  // namespace shakelab::rt

namespace shakelab::sysid {

inline constexpr EnumNames<Estimator, 4> kEstimatorNames{{{Estimator::kH1, "h1"},
                                                          {Estimator::kH2, "h2"},
                                                          {Estimator::kHv, "hv"},
                                                          {Estimator::kAuto, "auto"}}};
constexpr const auto& enum_names(Estimator) noexcept { return kEstimatorNames; }

inline constexpr EnumNames<ExcitationKind, 2> kExcitationKindNames{
    {{ExcitationKind::kFlat, "flat"}, {ExcitationKind::kShaped, "shaped"}}};
constexpr const auto& enum_names(ExcitationKind) noexcept { return kExcitationKindNames; }

}  // namespace shakelab::sysid

namespace shakelab::control {

inline constexpr EnumNames<ControllerKind, 4> kControllerKindNames{
    {{ControllerKind::kFlTvc, "fl_tvc"},
     {ControllerKind::kFl, "fl"},
     {ControllerKind::kClassical, "classical"},
     {ControllerKind::kOpenLoop, "open_loop"}}};
constexpr const auto& enum_names(ControllerKind) noexcept { return kControllerKindNames; }

inline constexpr EnumNames<Variant, 2> kVariantNames{
    {{Variant::kPaper, "paper"}, {Variant::kImproved, "improved"}}};
constexpr const auto& enum_names(Variant) noexcept { return kVariantNames; }

}  // namespace shakelab::control

namespace shakelab::signal {

inline constexpr EnumNames<Baseline, 3> kBaselineNames{{{Baseline::kNone, "none"},
                                                        {Baseline::kLinear, "linear"},
                                                        {Baseline::kQuadratic, "quadratic"}}};
constexpr const auto& enum_names(Baseline) noexcept { return kBaselineNames; }

}  // namespace shakelab::signal

namespace shakelab {

// Every table names each value 0..N-1 once, in order, with distinct names, up to the enum's
// last enumerator (enum_names.hpp).
static_assert(enum_table_complete_to(rt::TripReason::kIo));
static_assert(enum_table_complete_to(rt::SensorChannel::kValveCmd));
static_assert(enum_table_complete_to(rt::JobKind::kRun));
static_assert(enum_table_complete_to(rt::JobStatus::kRefused));
static_assert(enum_table_complete_to(rt::StopMode::kNull));
static_assert(enum_table_complete_to(rt::LoopState::kFault));
static_assert(enum_table_complete_to(rt::Pacing::kRealtime));
static_assert(enum_table_complete_to(rt::StopActuation::kValve));
static_assert(enum_table_complete_to(rt::StopFit::kPositionBlind));
static_assert(enum_table_complete_to(rt::CyclePhase::kDone));
static_assert(enum_table_complete_to(rt::LoopEventType::kResetRefused));
static_assert(enum_table_complete_to(sysid::Estimator::kAuto));
static_assert(enum_table_complete_to(sysid::ExcitationKind::kShaped));
static_assert(enum_table_complete_to(control::ControllerKind::kOpenLoop));
static_assert(enum_table_complete_to(control::Variant::kImproved));
static_assert(enum_table_complete_to(signal::Baseline::kQuadratic));

}  // namespace shakelab

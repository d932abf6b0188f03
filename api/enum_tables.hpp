#pragma once
/// @file The name tables of the API's own enums (engine/enum_names.hpp; the engine's are in
/// engine/enum_tables.hpp): the names specs and their JSON hold. One table per enum; to_string
/// and every parser read it (api/enum_json.hpp).
#include "api/conditioning.hpp"
#include "api/spec.hpp"
#include "engine/enum_tables.hpp"

namespace shakelab::api {

inline constexpr EnumNames<RandomWindow, 3> kRandomWindowNames{{{RandomWindow::kHann, "hann"},
                                                                {RandomWindow::kTukey, "tukey"},
                                                                {RandomWindow::kNone, "none"}}};
constexpr const auto& enum_names(RandomWindow) noexcept { return kRandomWindowNames; }

inline constexpr EnumNames<SweepLaw, 2> kSweepLawNames{
    {{SweepLaw::kLog, "log"}, {SweepLaw::kLinear, "linear"}}};
constexpr const auto& enum_names(SweepLaw) noexcept { return kSweepLawNames; }

inline constexpr EnumNames<RecordFormat, 2> kRecordFormatNames{
    {{RecordFormat::kSamples, "samples"}, {RecordFormat::kAt2, "at2"}}};
constexpr const auto& enum_names(RecordFormat) noexcept { return kRecordFormatNames; }

inline constexpr EnumNames<ConditioningMode, 2> kConditioningModeNames{
    {{ConditioningMode::kNone, "none"}, {ConditioningMode::kAuto, "auto"}}};
constexpr const auto& enum_names(ConditioningMode) noexcept { return kConditioningModeNames; }

static_assert(enum_table_complete_to(RandomWindow::kNone));
static_assert(enum_table_complete_to(SweepLaw::kLinear));
static_assert(enum_table_complete_to(RecordFormat::kAt2));
static_assert(enum_table_complete_to(ConditioningMode::kAuto));

}  // namespace shakelab::api

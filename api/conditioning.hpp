#pragma once
/// @file Conditioning of a recorded reference (spec `reference.conditioning`, CONTRACT.md):
/// typed value, strict parser and normalised JSON. What the options do is the engine's
/// (engine/signal/conditioning.hpp). Not real-time code.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/jobs/reference.hpp"

namespace shakelab::api {

enum class ConditioningMode { kNone, kAuto };

/// `"conditioning": {"mode": "none"|"auto", "baseline": "none"|"linear"|"quadratic",
/// "highpass_hz": number|"auto", "taper_s": number}`. mode none plays the record as given
/// (today's behaviour); auto applies the baseline, the zero-phase high-pass (highpass_hz, or
/// the lowest corner that keeps the record inside the table's envelope when "auto") and the
/// rest-to-rest tapers.
struct RecordConditioning {
  ConditioningMode mode = ConditioningMode::kNone;
  signal::Baseline baseline = signal::Baseline::kLinear;  ///< the engine's, named by its table
  std::optional<double> highpass_hz;                      ///< nullopt = "auto"
  double taper_s = 1.0;
  bool operator==(const RecordConditioning&) const = default;
};

/// Parses body[pointer] (absent = defaults, mode none). `record_dt_s` and `duration_s` bound
/// the corner (below the record's Nyquist frequency) and the tapers (at most half the
/// record). Throws ApiError 422 naming the field.
[[nodiscard]] RecordConditioning parse_conditioning(const nlohmann::json& body,
                                                    const std::string& pointer, double record_dt_s,
                                                    double duration_s);

/// What the conditioning did and cost (reference_summary.conditioning).
struct ConditioningSummary {
  RecordConditioning requested;
  /// The engine's report, its original peaks at the spec's level.
  jobs::ConditioningReport report;
};

[[nodiscard]] nlohmann::json to_json(const RecordConditioning& c);
[[nodiscard]] nlohmann::json to_json(const ConditioningSummary& s);
[[nodiscard]] const char* to_string(ConditioningMode m);

}  // namespace shakelab::api

#pragma once
/// @file The test specification (CONTRACT.md, POST /api/v1/specs): typed value, strict parser and
/// normalised JSON. A specification is immutable once created, so the normalised JSON (every
/// default filled in) is what the archive stores and what GET returns. Not real-time code.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/conditioning.hpp"
#include "engine/control/controller_config.hpp"
#include "engine/jobs/acceptance.hpp"

namespace shakelab::api {

/// What the parser checks a spec against; the server fills it from the config.
struct SpecLimits {
  double dt_s = 1e-4;             ///< control period; the Nyquist frequency is 1 / (2 dt_s)
  double max_duration_s = 600.0;  ///< longest reference or open-loop drive
  double valve_limit_v = 10.0;    ///< |samples_v| of an open-loop drive must not exceed it
  double stroke_limit_m = 0.14;   ///< check_reference_physics: peak |displacement|
  /// Record conditioning "highpass_hz": "auto" keeps the peaks below this share of the limits.
  double conditioning_margin = 0.9;
  double velocity_limit_m_s = 1.2;  ///< check_reference_physics: peak |velocity|
  double min_level_db = -40.0;
  double max_level_db = 12.0;
  int max_iterations = 20;  ///< classical method
  double max_gain = 2.0;    ///< classical method, gain in (0, max_gain) (2 diverges)
  std::size_t max_name_chars = 200;
  /// Sample period of a record or an open-loop drive as given: [min, max] s (it is resampled
  /// to dt_s; 1e-300 s would leave no sample, 1e6 s no motion).
  double min_record_dt_s = 1e-6;
  double max_record_dt_s = 1.0;
  std::size_t min_record_samples = 4;  ///< a record or drive with fewer is not a history
  double max_tvc_gain = 100.0;  ///< kd, kv, ka: far beyond the stable range (margins in README)
  /// check_reference_physics: the played reference must hold the run's fade-in and fade-out
  /// (config controller.fade_in_s + fade_out_s), or the job could not be prepared.
  double min_played_duration_s = 0.0;
  /// check_reference_physics: the largest acceleration the actuator can give the lightest
  /// moving mass, (Ps - PR) * Aw / (table + rod mass); 0 = not checked.
  double max_accel_m_s2 = 0.0;
  /// Defaults of the controller block (config "controller").
  control::Variant default_variant = control::Variant::kPaper;
  control::TvcGains default_tvc_gains{};
  double default_velocity_crossover_hz = 2.0;
  control::IfShaping default_if_shaping{};  ///< config controller.if_shaping
  double max_advance_samples = 10.0;        ///< if_shaping/advance_samples

  [[nodiscard]] double nyquist_hz() const { return 0.5 / dt_s; }
};

enum class RandomWindow { kHann, kTukey, kNone };
enum class SweepLaw { kLog, kLinear };
enum class RecordFormat { kSamples, kAt2 };

/// Band-limited gaussian random acceleration: exactly one of peak or rms is given.
struct RandomReference {
  double band_lo_hz = 1.0;
  double band_hi_hz = 80.0;
  double duration_s = 20.0;
  std::optional<double> peak_accel_m_s2;
  std::optional<double> rms_accel_m_s2;
  std::uint64_t seed = 1;
  RandomWindow window = RandomWindow::kHann;  ///< taper of the record ends
  bool operator==(const RandomReference&) const = default;
};

/// Constant-amplitude acceleration sine sweep from f0 to f1 (either direction).
struct SineSweepReference {
  double f0_hz = 1.0;
  double f1_hz = 80.0;
  double duration_s = 20.0;
  double amplitude_m_s2 = 1.0;
  SweepLaw sweep = SweepLaw::kLog;
  bool operator==(const SineSweepReference&) const = default;
};

/// A recorded acceleration history. `accel_m_s2` holds the samples as given (for AT2: converted
/// from g), NOT multiplied by `scale`; the played reference is scale * accel_m_s2 resampled to
/// the control period.
struct RecordReference {
  RecordFormat format = RecordFormat::kSamples;
  double dt_s = 0.0;
  std::vector<double> accel_m_s2;
  double scale = 1.0;
  std::string at2_text;  ///< the original file text (format at2), kept so the spec round-trips
  std::string title;     ///< AT2 header line 2 (format at2)
  /// How the record is made playable; the samples above stay as given, so it can be redone.
  RecordConditioning conditioning;
  [[nodiscard]] double duration_s() const { return dt_s * static_cast<double>(accel_m_s2.size()); }
  bool operator==(const RecordReference&) const = default;
};

using Reference = std::variant<RandomReference, SineSweepReference, RecordReference>;

/// A servovalve voltage record played as is (controller kind open_loop).
struct OpenLoopDrive {
  double dt_s = 1e-4;
  std::vector<double> samples_v;
  bool operator==(const OpenLoopDrive&) const = default;
};

struct ControllerSpec {
  control::ControllerConfig config;  ///< kind, variant, gains, classical iterations and gain
  OpenLoopDrive drive;               ///< open_loop only
};

/// Acceptance criteria; absent = not checked. A run passes only if it completed and every
/// criterion present passes.
struct Acceptance {
  std::optional<double> accel_error_rms_m_s2;        ///< run passes at or below this
  std::optional<double> abort_accel_error_rms_m_s2;  ///< sliding-window interlock trips above
  /// TRS of the measured acceleration against the RRS (the reference's own when the
  /// criterion's required shape is empty).
  std::optional<jobs::ResponseSpectrumCriterion> response_spectrum;
  std::optional<jobs::PsdCriterion> psd;  ///< Welch PSD, measured against the reference
  bool operator==(const Acceptance&) const = default;
};

struct SpecDocument {
  std::string name;
  std::string description;
  std::optional<Reference> reference;  ///< required unless the controller is open_loop
  ControllerSpec controller;
  Acceptance acceptance;
  double level_db = 0.0;  ///< 0 = as specified; the reference is scaled by 10^(level_db/20)
};

bool operator==(const ControllerSpec& a, const ControllerSpec& b);
bool operator==(const SpecDocument& a, const SpecDocument& b);

/// Parses and validates a spec body. Throws ApiError 422 naming the first offending field by
/// JSON Pointer (see CONTRACT.md for the rules).
[[nodiscard]] SpecDocument parse_spec(const nlohmann::json& body, const SpecLimits& limits);

/// Normalised JSON: every default filled in, fields of the chosen kinds only. Records keep
/// their samples (or AT2 text); see strip_bulky() for listings.
[[nodiscard]] nlohmann::json to_json(const SpecDocument& spec);

/// A copy of a normalised spec JSON without the bulky arrays: record `accel_m_s2` / `text` and
/// open-loop `samples_v` are replaced by `"samples": N` (listings, CONTRACT.md).
[[nodiscard]] nlohmann::json strip_bulky(const nlohmann::json& spec_json);

/// 10^(level_db / 20).
[[nodiscard]] double level_gain(double level_db);

/// Figures of the reference as it will be played (scale and level applied, at the control
/// period), computed by the engine (band-limited drift-free integration).
struct ReferenceSummary {
  double duration_s = 0.0;
  double dt_s = 0.0;
  std::size_t samples = 0;
  double peak_accel_m_s2 = 0.0;
  double rms_accel_m_s2 = 0.0;
  double peak_velocity_m_s = 0.0;
  double peak_displacement_m = 0.0;
  std::optional<ConditioningSummary> conditioning;  ///< records with conditioning only
};

/// Summary of sampled histories of the played reference (equal lengths; velocity and
/// displacement may be empty, their peaks are then 0). Throws std::invalid_argument on
/// mismatched lengths or dt_s <= 0.
[[nodiscard]] ReferenceSummary summarize_reference(double dt_s, const std::vector<double>& accel,
                                                   const std::vector<double>& velocity,
                                                   const std::vector<double>& displacement);

/// The physics checks the parser cannot make alone, on the reference as played: 422 at
/// "/reference" when a figure of the summary is not finite (a scale or level that overflows),
/// when it is shorter than limits.min_played_duration_s, or when its peak acceleration exceeds
/// limits.max_accel_m_s2, its peak displacement limits.stroke_limit_m or its peak velocity
/// limits.velocity_limit_m_s, saying by how much to scale it down (or "/level_db" when the
/// level raised it over).
void check_reference_physics(const SpecDocument& spec, const ReferenceSummary& summary,
                             const SpecLimits& limits);

[[nodiscard]] nlohmann::json to_json(const ReferenceSummary& summary);

// String forms used in JSON.
[[nodiscard]] const char* to_string(control::ControllerKind kind);
[[nodiscard]] const char* to_string(control::Variant variant);
[[nodiscard]] const char* to_string(RandomWindow window);
[[nodiscard]] const char* to_string(SweepLaw law);

}  // namespace shakelab::api

#pragma once
/// @file What the run report shows, gathered from the archive through the lab's views (the same
/// JSON as GET /runs/{id}, /specs/{id}, /identifications/{id}) plus what the report derives from
/// the archived signals: the reference displacement and the error spectrum. Off the loop; reads
/// only.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shakelab::server::lab {
class Lab;
}

namespace shakelab::server::report {

/// A plotted curve (time or frequency, value).
struct Trace {
  std::vector<double> x;
  std::vector<double> y;
};

struct ReportData {
  nlohmann::json run;             ///< the run view (GET /runs/{id}): status, request, metrics
  nlohmann::json spec;            ///< the spec view, null when it is gone
  nlohmann::json identification;  ///< the identification view, null when none
  bool has_signals = false;       ///< the run archived signals (an unplayed run has none)
  /// Time histories, decimated for the page with their peaks kept [s; m/s^2, m].
  Trace aref, a, err, d_ref, x;
  std::string d_ref_note;  ///< how the reference displacement was obtained, or why it is missing
  /// Welch PSDs of the reference and of the error aref - a over the tracking phase [Hz;
  /// (m/s^2)^2/Hz].
  Trace ref_psd, err_psd;
  double psd_resolution_hz = 0.0;
  std::string psd_note;  ///< why there is no error spectrum, when there is none
};

/// Points per time history on the page (each of 2 * kPlotBuckets min/max pairs keeps a peak).
inline constexpr std::size_t kPlotBuckets = 1200;

/// The report's data for run `id`: 404 for an unknown run, 409 while it is queued or running,
/// 410 once retention deleted its signals (api::ApiError, as GET /runs/{id}/signals answers).
[[nodiscard]] ReportData gather_report(const lab::Lab& lab, std::int64_t id);

}  // namespace shakelab::server::report

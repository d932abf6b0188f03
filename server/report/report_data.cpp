#include "server/report/report_data.hpp"

#include <algorithm>
#include <cmath>

#include "api/engine_reference.hpp"
#include "api/problem.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/psd.hpp"
#include "server/lab/lab.hpp"
#include "server/lab/settings.hpp"
#include "server/report/html.hpp"
#include "server/report/svg_plot.hpp"

namespace shakelab::server::report {
namespace {
using nlohmann::json;

// The page's points of a time history (peaks kept, report/svg_plot.hpp).
Trace time_trace(const std::vector<double>& v, double dt_s) {
  Trace t;
  for (const std::size_t i : envelope_indices(v, kPlotBuckets)) {
    t.x.push_back(static_cast<double>(i) * dt_s);
    t.y.push_back(v[i]);
  }
  return t;
}

json optional_view(auto&& get) {
  try {
    return get();
  } catch (const api::ApiError&) {
    return nullptr;  // deleted or unknown: the report says so
  }
}

// The reference displacement the TVC was given: the run's played reference integrated as the
// job builder integrates it (exactly from rest for a conditioned record, else band-limited over
// the reference's integration band).
void reference_displacement(const lab::Lab& lab, ReportData& r, const std::vector<double>& aref,
                            double dt_s) {
  if (!r.spec.is_object() || aref.size() < 16) {
    r.d_ref_note = "not available (no spec or too few samples)";
    return;
  }
  try {
    const auto limits = lab::spec_limits(lab.config());
    const auto spec = api::parse_spec(r.spec.at("spec"), limits);
    if (!spec.reference) {
      r.d_ref_note = "not available (the spec has no reference)";
      return;
    }
    const auto in = api::run_inputs(spec, dt_s, limits);
    std::vector<double> d;
    if (in.rest_to_rest) {
      d = signal::integrate_from_rest(aref, dt_s).displacement;
      r.d_ref_note = "exact double integral from rest of the played reference";
    } else {
      d = signal::integrate_band_limited(aref, dt_s, in.band_lo_hz, in.band_hi_hz).displacement;
      r.d_ref_note = "band-limited integral of the played reference over " +
                     number(in.band_lo_hz, 3) + "-" + number(in.band_hi_hz, 4) + " Hz";
    }
    r.d_ref = time_trace(d, dt_s);
  } catch (const std::exception& e) {
    r.d_ref_note = std::string("not available (") + e.what() + ")";
  }
}

// Welch PSDs of the reference and the error over the tracking phase, 0.1 Hz up to 500 Hz.
void error_spectrum(ReportData& r, const std::vector<double>& aref, const std::vector<double>& err,
                    double dt_s) {
  const auto& m = r.run.value("metrics", json::object());
  double tracked_s = m.is_object() ? m.value("duration_s", 0.0) : 0.0;
  std::size_t n = std::min(aref.size(), err.size());
  if (tracked_s > 0) n = std::min(n, static_cast<std::size_t>(std::llround(tracked_s / dt_s)));
  const double duration = static_cast<double>(n) * dt_s;
  if (duration < 1.0) {
    r.psd_note = "the run tracked less than 1 s: no error spectrum";
    return;
  }
  // About seven averaged segments, never finer than 0.1 Hz.
  r.psd_resolution_hz = std::max(0.1, 4.0 / duration);
  const auto pr = signal::welch_psd(std::span(aref.data(), n), dt_s, r.psd_resolution_hz);
  const auto pe = signal::welch_psd(std::span(err.data(), n), dt_s, r.psd_resolution_hz);
  const double f_max = std::min(500.0, 0.5 / dt_s);
  for (std::size_t k = 1; k < pe.freq_hz.size() && pe.freq_hz[k] <= f_max; ++k) {
    r.err_psd.x.push_back(pe.freq_hz[k]);
    r.err_psd.y.push_back(pe.density[k]);
    r.ref_psd.x.push_back(pr.freq_hz[k]);
    r.ref_psd.y.push_back(pr.density[k]);
  }
}

}  // namespace

ReportData gather_report(const lab::Lab& lab, std::int64_t id) {
  const auto& views = lab.views();
  ReportData r;
  r.run = views.run(id);  // 404
  const std::string status = r.run.value("status", "");
  if (status == "queued" || status == "running")
    throw api::conflict("run " + std::to_string(id) +
                        " has not finished; its report is available once it has");
  if (r.run.contains("spec_id") && r.run["spec_id"].is_number_integer())
    r.spec = optional_view([&] { return views.spec(r.run["spec_id"].get<std::int64_t>()); });
  if (r.run.contains("identification_id") && r.run["identification_id"].is_number_integer()) {
    r.identification = optional_view(
        [&] { return views.identification(r.run["identification_id"].get<std::int64_t>()); });
  }
  // 410 when retention deleted the signals, as GET /runs/{id}/signals answers.
  auto set = views.run_signals(id, {"aref", "a", "err", "x"});
  auto signal = [&](const char* name) -> std::vector<double> {
    for (auto& [n, v] : set.signals)
      if (n == name) return std::move(v);
    return {};
  };
  const auto aref = signal("aref"), a = signal("a"), err = signal("err"), x = signal("x");
  r.has_signals = !aref.empty() && !a.empty();
  if (!r.has_signals) {
    r.d_ref_note = r.psd_note = "the run archived no signals (it was not played)";
    return r;
  }
  const double dt = set.dt_s;
  r.aref = time_trace(aref, dt);
  r.a = time_trace(a, dt);
  if (!err.empty()) r.err = time_trace(err, dt);
  if (!x.empty()) r.x = time_trace(x, dt);
  reference_displacement(lab, r, aref, dt);
  error_spectrum(r, aref, err, dt);
  return r;
}

}  // namespace shakelab::server::report

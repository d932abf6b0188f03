#include "server/report/report_page.hpp"

#include <cmath>

#include "server/report/html.hpp"
#include "server/report/svg_plot.hpp"

namespace shakelab::server::report {
namespace {
using nlohmann::json;

constexpr const char* kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:24px auto;max-width:940px;color:#222}
h1{font-size:22px;margin:0 0 4px} h2{font-size:17px;border-bottom:1px solid #ccc;margin-top:28px}
.verdict{display:inline-block;font-weight:bold;padding:4px 12px;border-radius:4px;color:#fff}
.PASS{background:#2a7d2a} .FAIL,.INCOMPLETE{background:#b22222} .NONE{background:#777}
table{border-collapse:collapse} .kv th{text-align:left;vertical-align:top;padding:3px 12px 3px 0;
white-space:nowrap} .kv td,.inner td,.inner th{padding:3px 8px;border-bottom:1px solid #eee}
.note{color:#555;font-style:italic} svg.plot{display:block;margin:8px 0;font-size:11px}
svg .frame{fill:none;stroke:#444} svg .grid{stroke:#e4e4e4} svg .title{font-weight:bold;font-size:13px}
svg .series{fill:none;stroke-width:1.2} svg .band{fill-opacity:.22;stroke:none}
footer{margin-top:32px;color:#777;font-size:12px}
)";

std::vector<double> numbers(const json& v) {
  std::vector<double> out;
  if (!v.is_array()) return out;
  for (const auto& e : v) out.push_back(e.is_number() ? e.get<double>() : std::nan(""));
  return out;
}

std::string note(const std::string& text) { return "<p class=\"note\">" + escape(text) + "</p>"; }

std::string verdict_section(const ReportData& d, const std::string& word) {
  const json& run = d.run;
  const json& m = at(run, "metrics");
  std::string o = "<section id=\"verdict\"><h2>Verdict</h2><p><span class=\"verdict " +
                  std::string(word == "NO CRITERIA" ? "NONE" : word) + "\" id=\"verdict-word\">" +
                  word + "</span> run " + cell(at(run, "status"));
  if (at(run, "abort_reason").is_string())
    o += ": stopped by " + cell(at(run, "abort_reason")) + " at " + cell(at(run, "abort_time_s")) +
         " s (" + cell(at(run, "abort_detail")) + ")";
  if (at(run, "error").is_string()) o += "; " + cell(at(run, "error"));
  o += "</p>";
  const json& reasons = at(at(m, "acceptance"), "reasons");
  if (reasons.is_array() && !reasons.empty()) {
    o += "<ul id=\"reasons\">";
    for (const auto& r : reasons) o += "<li>" + cell(r) + "</li>";
    o += "</ul>";
  } else if (word == "PASS") {
    o += note("every criterion of the spec was met");
  } else if (word == "NO CRITERIA") {
    o += note("the spec states no acceptance criterion");
  }
  // Every tracking figure the server reports (measured, true, as given, as played, ...).
  std::string t;
  if (m.is_object())
    for (const auto& [k, v] : m.items())
      if ((k.rfind("accel_error_", 0) == 0 || k.find("peak_") == 0) && v.is_number())
        t += "<tr><th>" + escape(k) + "</th><td>" + cell(v) + "</td></tr>";
  // Issue 19: the error against the reference as the user gave it besides the one as played.
  if (at(m, "reference_as_given").is_boolean()) {
    std::string played = m["reference_as_given"].get<bool>()
                             ? "as given"
                             : "changed from the one given by " +
                                   cell(at(m, "reference_difference_rms_m_s2")) + " m/s\u00b2 rms";
    if (at(m, "reference_reason").is_string())
      played += " (" + cell(at(m, "reference_reason")) + ")";
    t += "<tr><th>reference played</th><td id=\"reference-played\">" + played + "</td></tr>";
  }
  for (const char* k : {"response_spectrum", "psd"}) {
    const json& c = at(m, k);
    if (!c.is_object()) continue;
    std::string s =
        at(c, "passed").is_boolean() ? (c["passed"].get<bool>() ? "met" : "missed") : "not judged";
    if (std::string(k) == "response_spectrum")
      s += ", TRS/RRS " + cell(at(c, "ratio_min")) + " to " + cell(at(c, "ratio_max"));
    else
      s += ", worst line " + cell(at(c, "worst_db")) + " dB at " + cell(at(c, "worst_freq_hz")) +
           " Hz";
    if (at(c, "error").is_string()) s += " (" + cell(at(c, "error")) + ")";
    t += "<tr><th>" + std::string(k) + "</th><td>" + s + "</td></tr>";
  }
  if (!t.empty()) o += "<table class=\"kv\" id=\"figures\">" + t + "</table>";
  return o + "</section>";
}

Plot make_plot(std::string id, std::string title, Axis x, Axis y) {
  Plot p;
  p.id = std::move(id);
  p.title = std::move(title);
  p.x = std::move(x);
  p.y = std::move(y);
  return p;
}

Series series(const Trace& t, std::string label, std::string color, bool dashed = false) {
  return Series{std::move(label), t.x, t.y, std::move(color), dashed};
}

std::string time_section(const ReportData& d) {
  std::string o = "<section id=\"time\"><h2>Time histories</h2>";
  if (!d.has_signals) return o + note(d.psd_note) + "</section>";
  const std::string status = d.run.value("status", "");
  if (status != "completed")
    o += note("the recording includes the stop and the return to centre after the run ended");
  Plot acc =
      make_plot("plot-accel", "Table acceleration", {"time [s]"}, {"acceleration [m/s\u00b2]"});
  acc.series = {series(d.aref, "reference", "#1f77b4"), series(d.a, "measured", "#d62728")};
  o += render_svg(acc);
  Plot err = make_plot("plot-error-time", "Acceleration error (reference - measured)", {"time [s]"},
                       {"error [m/s\u00b2]"});
  err.series = {series(d.err, "error", "#9467bd")};
  o += render_svg(err);
  Plot disp =
      make_plot("plot-displacement", "Table displacement", {"time [s]"}, {"displacement [m]"});
  if (!d.d_ref.x.empty()) disp.series.push_back(series(d.d_ref, "reference", "#1f77b4"));
  disp.series.push_back(series(d.x, "measured", "#d62728"));
  o += render_svg(disp) + note("reference displacement: " + d.d_ref_note);
  return o + "</section>";
}

std::string trs_section(const ReportData& d) {
  std::string o = "<section id=\"trs\"><h2>Response spectrum (TRS against RRS)</h2>";
  const json& c = at(at(d.run, "metrics"), "response_spectrum");
  const json& crit = at(at(at(d.spec, "spec"), "acceptance"), "response_spectrum");
  if (!c.is_object() || !at(c, "freq_hz").is_array())
    return o +
           note(crit.is_object() ? "no response spectrum was computed for this run"
                                 : "the spec has no response-spectrum criterion") +
           "</section>";
  const auto f = numbers(at(c, "freq_hz")), req = numbers(at(c, "required"));
  Plot p =
      make_plot("plot-trs", "Pseudo-acceleration, " + cell(at(crit, "damping_ratio")) + " damping",
                {"frequency [Hz]", true}, {"pseudo-acceleration [m/s\u00b2]", true});
  const double lo =
      at(crit, "lower_tolerance").is_number() ? crit["lower_tolerance"].get<double>() : -0.1;
  const double hi =
      at(crit, "upper_tolerance").is_number() ? crit["upper_tolerance"].get<double>() : 0.3;
  Band b{"tolerance " + number(lo * 100, 3) + "/+" + number(hi * 100, 3) + " %", f, req, req,
         "#2ca02c"};
  for (std::size_t i = 0; i < req.size(); ++i) {
    b.lo[i] = req[i] * (1 + lo);
    b.hi[i] = req[i] * (1 + hi);
  }
  p.bands.push_back(std::move(b));
  p.series = {Series{"RRS (required)", f, req, "#1f77b4", true},
              Series{"TRS (achieved)", f, numbers(at(c, "achieved")), "#d62728"}};
  return o + render_svg(p) + "</section>";
}

std::string psd_section(const ReportData& d) {
  std::string o = "<section id=\"psd\"><h2>PSD against its band</h2>";
  const json& c = at(at(d.run, "metrics"), "psd");
  const json& crit = at(at(at(d.spec, "spec"), "acceptance"), "psd");
  if (!c.is_object() || !at(c, "freq_hz").is_array())
    return o +
           note(!crit.is_object()            ? "the spec has no PSD criterion"
                : at(c, "error").is_string() ? c["error"].get<std::string>()
                                             : "no PSD was computed for this run") +
           "</section>";
  const auto f = numbers(at(c, "freq_hz")), ref = numbers(at(c, "reference"));
  const double tol = at(crit, "tolerance_db").is_number() ? crit["tolerance_db"].get<double>() : 3;
  Plot p = make_plot("plot-psd", "Acceleration PSD", {"frequency [Hz]", true},
                     {"PSD [(m/s\u00b2)\u00b2/Hz]", true});
  Band b{"\u00b1" + number(tol, 3) + " dB", f, ref, ref, "#2ca02c"};
  for (std::size_t i = 0; i < ref.size(); ++i) {
    b.lo[i] = ref[i] * std::pow(10.0, -tol / 10);
    b.hi[i] = ref[i] * std::pow(10.0, tol / 10);
  }
  p.bands.push_back(std::move(b));
  p.series = {Series{"reference", f, ref, "#1f77b4", true},
              Series{"measured", f, numbers(at(c, "measured")), "#d62728"}};
  return o + render_svg(p) + "</section>";
}

std::string error_section(const ReportData& d) {
  std::string o = "<section id=\"error\"><h2>Error spectrum</h2>";
  if (d.err_psd.x.empty()) return o + note(d.psd_note) + "</section>";
  Plot p = make_plot("plot-error", "PSD of the reference and of the error (reference - measured)",
                     {"frequency [Hz]", true}, {"PSD [(m/s\u00b2)\u00b2/Hz]", true});
  p.log_y_decades = 8;  // a record's anti-alias roll-off would otherwise fill the plot
  p.series = {series(d.ref_psd, "reference", "#1f77b4"), series(d.err_psd, "error", "#d62728")};
  o += render_svg(p) + note("Welch, Hann, 50 % overlap, " + number(d.psd_resolution_hz, 3) +
                            " Hz lines, over the tracking phase");
  const json& bands = at(at(d.run, "metrics"), "band_rms_error_m_s2");
  if (bands.is_array() && !bands.empty()) {
    o += "<table class=\"inner\" id=\"band-errors\"><tr><th>band [Hz]</th><th>rms error "
         "[m/s&#178;]</th></tr>";
    for (const auto& b : bands)
      o += "<tr><td>" + cell(at(at(b, "band_hz"), std::size_t{0})) + "-" +
           cell(at(at(b, "band_hz"), std::size_t{1})) + "</td><td>" + cell(at(b, "rms_m_s2")) +
           "</td></tr>";
    o += "</table>";
  }
  return o + "</section>";
}

std::string metrics_section(const json& run) {
  const json& m = at(run, "metrics");
  std::string o = "<section id=\"metrics\"><h2>All figures</h2>";
  if (!m.is_object()) return o + note("the run has no metrics") + "</section>";
  o += "<table class=\"kv\">";
  for (const auto& [k, v] : m.items()) {
    if (v.is_array() || k == "response_spectrum" || k == "psd" || k == "pre_runs") continue;
    o += "<tr><th>" + escape(k) + "</th><td>" + (v.is_object() ? pairs(v) : cell(v)) + "</td></tr>";
  }
  return o + "</table></section>";
}

}  // namespace

const json& at(const json& j, const char* key) {
  static const json null_value;
  return j.is_object() && j.contains(key) ? j.at(key) : null_value;
}

const json& at(const json& j, std::size_t index) {
  static const json null_value;
  return j.is_array() && index < j.size() ? j.at(index) : null_value;
}

std::string pairs(const json& obj) {
  if (!obj.is_object()) return cell(obj);
  std::string out;
  for (const auto& [k, v] : obj.items()) {
    if (v.is_object()) continue;
    if (!out.empty()) out += ", ";
    out += escape(k) + " " + cell(v);
  }
  return out;
}

std::string cell(const json& v) {
  if (v.is_null()) return "n/a";
  if (v.is_number()) return number(v.get<double>(), 6);
  if (v.is_string()) return escape(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return escape(v.dump(-1, ' ', false, json::error_handler_t::replace));
}

std::string verdict_word(const json& run) {
  const std::string status = run.value("status", "");
  if (status != "completed") return "INCOMPLETE";
  const json& passed = at(at(run, "metrics"), "acceptance_passed");
  if (!passed.is_boolean()) return "NO CRITERIA";
  return passed.get<bool>() ? "PASS" : "FAIL";
}

std::string render_report(const ReportData& d, const std::string& version) {
  const std::string word = verdict_word(d.run);
  const std::string name = d.spec.is_object() ? d.spec.value("name", "") : "(spec unavailable)";
  const std::string id = cell(at(d.run, "id"));
  std::string o = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Run " +
                  id + " - " + escape(name) + " - " + word + "</title><style>" + kStyle +
                  "</style></head><body><header><h1>Test report: run " + id + ", " + escape(name) +
                  "</h1><p>ShakeLab run report, table " + cell(at(d.run, "table_name")) +
                  "</p></header>";
  o += verdict_section(d, word);
  o += conditions_section(d);
  o += time_section(d);
  o += trs_section(d);
  o += psd_section(d);
  o += error_section(d);
  o += metrics_section(d.run);
  o += "<footer>ShakeLab " + escape(version) +
       ". The verdict is the server's own (GET /api/v1/runs/" + id +
       ", metrics.acceptance).</footer></body></html>\n";
  return o;
}

}  // namespace shakelab::server::report

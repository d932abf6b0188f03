// The report's test conditions: what was played, on what, how, and after which pre-runs.
#include "server/report/html.hpp"
#include "server/report/report_page.hpp"

namespace shakelab::server::report {
namespace {
using nlohmann::json;

std::string row(const std::string& name, const std::string& value_html) {
  return "<tr><th>" + escape(name) + "</th><td>" + value_html + "</td></tr>";
}

std::string spec_rows(const json& spec) {
  if (!spec.is_object()) return row("spec", "deleted or unavailable");
  std::string o = row("spec", escape(spec.value("name", "")) + " (id " + cell(at(spec, "id")) +
                                  ", table " + cell(at(spec, "table_name")) + ")");
  const json& body = at(spec, "spec");
  if (at(body, "description").is_string() && !body["description"].get<std::string>().empty())
    o += row("description", cell(at(body, "description")));
  const json& ref = at(body, "reference");
  if (ref.is_object()) {
    std::string kind = escape(ref.value("kind", "?"));
    if (ref.contains("format")) kind += " (" + cell(at(ref, "format")) + ")";
    json shown;
    for (const auto& [k, v] : ref.items())
      if (k != "kind" && k != "format" && k != "text" && k != "accel_m_s2" && !v.is_object())
        shown[k] = v;
    o += row("reference", kind + (shown.is_null() ? "" : ": " + pairs(shown)));
  } else {
    o += row("reference", "none (open-loop drive)");
  }
  const json& sum = at(spec, "reference_summary");
  if (sum.is_object()) o += row("reference as played at the spec's level", pairs(sum));
  const json& cond = at(ref, "conditioning");
  const json& did = at(sum, "conditioning");
  if (cond.is_object()) {
    std::string c = pairs(cond);
    if (did.is_object()) {
      c += "<br>done: " + pairs(did);
      if (at(did, "original").is_object())
        c += "<br>record as given: " + pairs(at(did, "original"));
    }
    o += row("conditioning", c);
  }
  const json& ctl = at(body, "controller");
  std::string c = pairs(ctl);
  if (at(ctl, "tvc_gains").is_object()) c += "; TVC gains " + pairs(at(ctl, "tvc_gains"));
  o += row("controller", c);
  const json& acc = at(body, "acceptance");
  std::string a = pairs(acc);
  for (const char* k : {"response_spectrum", "psd"}) {
    if (!at(acc, k).is_object()) continue;
    std::string crit = pairs(at(acc, k));
    const json& req = at(at(acc, k), "required");
    if (req.is_object())
      crit += ", required: a given RRS of " + std::to_string(at(req, "freq_hz").size()) + " lines";
    a += "<br>" + escape(k) + ": " + crit;
  }
  o += row("acceptance criteria", a);
  return o;
}

// The estimator used, and what was asked when that differs (auto chooses one, issue 19).
std::string estimator(const json& ident) {
  const json& asked = at(at(ident, "request"), "estimator");
  const json& used = at(at(ident, "quality"), "estimator");
  if (!used.is_string() || used == asked) return cell(asked);
  std::string out = cell(used) + " (asked " + cell(asked) + ")";
  if (at(at(ident, "quality"), "estimator_reason").is_string())
    out += ": " + cell(at(at(ident, "quality"), "estimator_reason"));
  return out;
}

std::string identification_rows(const json& run, const json& ident) {
  if (!at(run, "identification_id").is_number()) return row("identification", "none");
  if (!ident.is_object())
    return row("identification", cell(at(run, "identification_id")) + " (unavailable)");
  const json& rq = at(ident, "request");
  std::string o = "id " + cell(at(ident, "id")) + ", " + cell(at(ident, "status")) +
                  (ident.value("approved", false) ? ", approved" : ", not approved now") +
                  ", estimator " + estimator(ident) + ", " + cell(at(rq, "blocks")) + " blocks x " +
                  cell(at(rq, "block_duration_s")) + " s";
  const json& q = at(ident, "quality");
  if (q.is_object())
    o += "; coherence in band: mean " + cell(at(q, "mean_coherence_in_band")) + ", min " +
         cell(at(q, "min_coherence_in_band"));
  if (at(rq, "simulation").is_object()) o += "; simulation " + pairs(at(rq, "simulation"));
  return row("identification", o);
}

std::string pre_runs_rows(const json& metrics) {
  const json& pre = at(metrics, "pre_runs");
  if (!pre.is_array() || pre.empty()) return row("pre-runs", "none");
  std::string t =
      "<table class=\"inner\"><tr><th>run</th><th>level [dB]</th><th>status</th>"
      "<th>rms error [m/s&#178;]</th><th>refinement</th></tr>";
  for (const auto& p : pre) {
    t += "<tr><td>" + cell(at(p, "run_id")) + "</td><td>" + cell(at(p, "level_db")) + "</td><td>" +
         cell(at(p, "status")) + "</td><td>" + cell(at(p, "accel_error_rms_m_s2")) + "</td><td>" +
         pairs(at(p, "refinement")) + "</td></tr>";
  }
  return row("pre-runs", t + "</table>");
}

}  // namespace

std::string conditions_section(const ReportData& d) {
  const json& run = d.run;
  const json& rq = at(run, "request");
  std::string o = "<section id=\"conditions\"><h2>Test conditions</h2><table class=\"kv\">";
  o += spec_rows(d.spec);
  o += row("level", cell(at(run, "level_db")) + " dB (spec " +
                        cell(at(at(d.spec, "spec"), "level_db")) + " dB)");
  o += identification_rows(run, d.identification);
  o += pre_runs_rows(at(run, "metrics"));
  if (at(run, "parent_run_id").is_number())
    o += row("pre-run of", "run " + cell(at(run, "parent_run_id")));
  const json& sim = at(rq, "simulation");
  o += row("simulation", sim.is_object()
                             ? "noise " + cell(at(sim, "noise")) + ", seed " + cell(at(sim, "seed"))
                             : "not given (the server's defaults)");
  o += row("pacing", rq.contains("pace") && !at(rq, "pace").is_null()
                         ? cell(at(rq, "pace"))
                         : "not given (the server's configured pace)");
  o += row("table", cell(at(run, "table_name")));
  o += row("requested", "by " + cell(at(run, "created_by")) + " at " + cell(at(run, "created_at")));
  o += row("played", cell(at(run, "started_at")) + " to " + cell(at(run, "finished_at")));
  return o + "</table></section>";
}

}  // namespace shakelab::server::report

#include "server/export/archive_export.hpp"

#include <nlohmann/json.hpp>

#include <map>

namespace shakelab::exporting {

namespace {

using nlohmann::json;

struct Described {
  const char* units;
  const char* long_name;
};

// The archived channels (server/lab) and spectra (engine/sysid FrequencyResponse), in SI.
const std::map<std::string, Described, std::less<>>& known_units() {
  static const std::map<std::string, Described, std::less<>> kUnits{
      {"aref", {"m/s^2", "reference table acceleration"}},
      {"a", {"m/s^2", "measured table acceleration"}},
      {"err", {"m/s^2", "acceleration error aref - a"}},
      {"x", {"m", "table displacement"}},
      {"dp", {"N/s", "pressure-force rate A (dp1 - dp2)/dt"}},
      {"ysp", {"m", "servovalve spool position"}},
      {"u", {"V", "servovalve command"}},
      {"p1", {"Pa", "chamber 1 pressure"}},
      {"p2", {"Pa", "chamber 2 pressure"}},
      {"load_cell", {"N", "load cell force"}},
      {"coherence", {"1", "ordinary coherence force -> acceleration"}},
      {"af", {"(m/s^2)/N", "acceleration over force"}},
      {"frf", {"(m/s^2)/(N/s)", "acceleration over force rate"}},
      {"if", {"(N/s)/(m/s^2)", "inverse FRF (drive filter), zero outside the band"}},
      {"voltage_coherence", {"1", "ordinary coherence voltage -> acceleration"}},
      {"voltage_af", {"(m/s^2)/V", "acceleration over valve voltage (H1)"}},
      {"voltage_frf", {"(m/s^2)/V", "acceleration over valve voltage (H1)"}},
      {"voltage_if", {"V/(m/s^2)", "inverse voltage FRF"}},
  };
  return kUnits;
}

std::vector<Attribute> described(const std::string& name, const char* part = nullptr) {
  std::vector<Attribute> out;
  const auto it = known_units().find(name);
  if (it == known_units().end()) return out;
  out.push_back({"units", std::string(it->second.units)});
  std::string ln = it->second.long_name;
  if (part != nullptr) ln += std::string(" (") + part + " part)";
  out.push_back({"long_name", ln});
  return out;
}

void add_text(std::vector<Attribute>& attrs, const std::string& name,
              const std::optional<std::string>& value) {
  if (value) attrs.push_back({name, *value});
}

// Numbers and strings of a JSON document as PREFIX_key_subkey attributes: the figures a reader
// filters on (metrics, hydraulic parameters) without parsing JSON.
void flatten(std::vector<Attribute>& attrs, const std::string& prefix, const json& j) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten(attrs, prefix + "_" + k, v);
  } else if (j.is_number_integer()) {
    attrs.push_back({prefix, static_cast<std::int64_t>(j.get<long long>())});
  } else if (j.is_number()) {
    attrs.push_back({prefix, j.get<double>()});
  } else if (j.is_boolean()) {
    attrs.push_back({prefix, static_cast<std::int64_t>(j.get<bool>() ? 1 : 0)});
  } else if (j.is_string()) {
    attrs.push_back({prefix, j.get<std::string>()});
  }  // arrays and nulls: in the *_json attribute only
}

void add_document(std::vector<Attribute>& attrs, const std::string& name,
                  const std::optional<std::string>& text, bool flat) {
  if (!text) return;
  attrs.push_back({name + "_json", *text});
  if (!flat) return;
  const json j = json::parse(*text, nullptr, false);
  if (!j.is_discarded()) flatten(attrs, name, j);
}

std::vector<Attribute> common(const std::string& kind, std::int64_t id, const std::string& table) {
  return {{"Conventions", std::string("CF-1.8")},
          {"title", "ShakeLab " + kind + " " + std::to_string(id) + " of table " + table},
          {"institution", std::string("ShakeLab servo-hydraulic shake table")},
          {"source", std::string("ShakeLab ") + SHAKELAB_VERSION},
          {"table_name", table},
          {kind + "_id", id}};
}

}  // namespace

Dataset run_dataset(const storage::RunRecord& run, const std::optional<storage::SpecRecord>& spec,
                    const std::vector<storage::Signal>& signals) {
  Dataset ds;
  ds.attributes = common("run", run.id, run.table_name);
  auto& g = ds.attributes;
  g.push_back({"status", std::string(storage::to_string(run.status))});
  g.push_back({"spec_id", run.spec_id});
  if (run.identification_id) g.push_back({"identification_id", *run.identification_id});
  g.push_back({"level_db", run.level_db});
  g.push_back({"created_at", run.created_at});
  g.push_back({"created_by", run.created_by});
  add_text(g, "started_at", run.started_at);
  add_text(g, "finished_at", run.finished_at);
  add_text(g, "abort_reason", run.abort_reason);
  add_text(g, "abort_detail", run.abort_detail);
  if (run.abort_time_s) g.push_back({"abort_time_s", *run.abort_time_s});
  add_text(g, "error", run.error);
  add_text(g, "signals_deleted_at", run.signals_deleted_at);
  if (spec) {
    g.push_back({"spec_name", spec->name});
    g.push_back({"reference_kind", spec->reference_kind});
    g.push_back({"controller_kind", spec->controller_kind});
    add_document(g, "spec", spec->document, false);
  }
  add_document(g, "metric", run.metrics, true);
  add_document(g, "request", run.request, false);

  // One time axis per distinct (step, length); the first is "time".
  std::map<std::pair<double, std::size_t>, std::string> axes;
  for (const auto& s : signals) {
    const auto key = std::make_pair(s.dt_s, s.samples.size());
    auto it = axes.find(key);
    if (it == axes.end()) {
      const std::string dim = axes.empty() ? "time" : "time_" + s.name;
      it = axes.emplace(key, dim).first;
      ds.dimensions.push_back({dim, s.samples.size()});
      Variable t{dim, {dim}, std::vector<double>(s.samples.size()), {}};
      for (std::size_t i = 0; i < t.data.size(); ++i) t.data[i] = s.dt_s * static_cast<double>(i);
      t.attributes = {{"units", std::string("s")},
                      {"long_name", std::string("time since the start of the run")},
                      {"sample_interval_s", s.dt_s}};
      ds.variables.push_back(std::move(t));
    }
    ds.variables.push_back({s.name, {it->second}, s.samples, described(s.name)});
  }
  return ds;
}

Dataset identification_dataset(const storage::IdentificationRecord& ident,
                               const storage::Spectra& spectra) {
  Dataset ds;
  ds.attributes = common("identification", ident.id, ident.table_name);
  auto& g = ds.attributes;
  g.push_back({"status", std::string(storage::to_string(ident.status))});
  g.push_back({"approved", static_cast<std::int64_t>(ident.approved ? 1 : 0)});
  g.push_back({"created_at", ident.created_at});
  g.push_back({"created_by", ident.created_by});
  add_text(g, "started_at", ident.started_at);
  add_text(g, "finished_at", ident.finished_at);
  add_text(g, "error", ident.error);
  add_document(g, "hydraulics", ident.hydraulics, true);
  add_document(g, "quality", ident.quality, true);
  add_document(g, "request", ident.request, false);

  // Frequency axes: freq_hz -> frequency, voltage_freq_hz -> voltage_frequency.
  std::map<std::string, std::size_t> axis_length;
  for (const auto& [name, dim] : {std::pair<std::string, std::string>{"freq_hz", "frequency"},
                                  {"voltage_freq_hz", "voltage_frequency"}}) {
    const auto it = spectra.real.find(name);
    if (it == spectra.real.end()) continue;
    ds.dimensions.push_back({dim, it->second.size()});
    axis_length[dim] = it->second.size();
    ds.variables.push_back(
        {dim,
         {dim},
         it->second,
         {{"units", std::string("Hz")}, {"long_name", std::string("frequency")}}});
  }
  auto axis_for = [&](const std::string& name, std::size_t n) {
    const std::string dim = name.rfind("voltage_", 0) == 0 ? "voltage_frequency" : "frequency";
    const auto it = axis_length.find(dim);
    if (it != axis_length.end() && it->second == n) return dim;
    const std::string own = "n_" + name;  // a spectrum of another length: an index axis
    ds.dimensions.push_back({own, n});
    axis_length[own] = n;
    return own;
  };
  for (const auto& [name, values] : spectra.real) {
    if (name == "freq_hz" || name == "voltage_freq_hz") continue;
    ds.variables.push_back({name, {axis_for(name, values.size())}, values, described(name)});
  }
  for (const auto& [name, values] : spectra.complex) {
    const std::string dim = axis_for(name, values.size());
    Variable re{name + "_real", {dim}, {}, described(name, "real")};
    Variable im{name + "_imag", {dim}, {}, described(name, "imaginary")};
    for (const auto& v : values) {
      re.data.push_back(v.real());
      im.data.push_back(v.imag());
    }
    ds.variables.push_back(std::move(re));
    ds.variables.push_back(std::move(im));
  }
  return ds;
}

}  // namespace shakelab::exporting

#include "server/config/config.hpp"

#include "storage/records.hpp"

#include "engine/control/response_shaping.hpp"
#include "engine/enum_tables.hpp"
#include "engine/io/io_enum_tables.hpp"
#include "engine/plant/plant_state.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace shakelab::server {
namespace {

using nlohmann::json;

/// One object of the config file. Every key read is remembered, so that `finish()` can reject
/// the keys nobody asked for: a typo in a lab config must not pass silently.
// "fast or realtime", "h1, h2, hv or auto": the names of E, from its table.
template <NamedEnum E>
std::string choices() {
  std::string names;
  const auto& table = enum_names(E{});
  for (std::size_t i = 0; i < table.size(); ++i)
    names += (i == 0 ? "" : i + 1 == table.size() ? " or " : ", ") + std::string(table[i].name);
  return names;
}

class Section {
 public:
  Section(const json& obj, std::string path, const std::string& file)
      : obj_(obj), path_(std::move(path)), file_(file) {
    if (!obj_.is_object()) fail(path_.empty() ? "(top level)" : path_, "expected an object");
  }

  template <typename T>
  void get(const char* key, T& out) {
    seen_.insert(key);
    auto it = obj_.find(key);
    if (it == obj_.end()) return;
    const std::string where = name(key);
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) fail(where, "expected true or false");
      out = it->get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer()) fail(where, "expected an integer");
      // A value that does not fit T (a negative size, 1e10 for an int) must not wrap.
      if (it->is_number_unsigned()) {
        if (it->template get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
          fail(where, "out of range");
      } else {
        const auto v = it->template get<std::int64_t>();
        if (v < 0 && !std::is_signed_v<T>) fail(where, "must not be negative");
        if (std::is_signed_v<T> && (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                                    v > static_cast<std::int64_t>(std::numeric_limits<T>::max())))
          fail(where, "out of range");
      }
      out = it->get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!it->is_number()) fail(where, "expected a number");
      out = it->get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!it->is_string()) fail(where, "expected a string");
      out = it->get<std::string>();
    } else if constexpr (NamedEnum<T>) {
      // The names come from the enum's one table (engine/enum_tables.hpp).
      const std::string names = choices<T>();
      if (!it->is_string()) fail(where, "expected " + names);
      const auto v = enum_from_name<T>(it->template get_ref<const std::string&>());
      if (!v) fail(where, "expected " + names + ", got \"" + it->get<std::string>() + "\"");
      out = *v;
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      if (!it->is_array()) fail(where, "expected an array of strings");
      out.clear();
      for (const auto& v : *it) {
        if (!v.is_string()) fail(where, "expected an array of strings");
        out.push_back(v.get<std::string>());
      }
    } else {
      static_assert(sizeof(T) == 0, "unsupported config type");
    }
  }

  void get_band(const char* key, double& lo, double& hi) {
    seen_.insert(key);
    auto it = obj_.find(key);
    if (it == obj_.end()) return;
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
      fail(name(key), "expected [low_hz, high_hz]");
    lo = (*it)[0].get<double>();
    hi = (*it)[1].get<double>();
  }

  /// A nested object; absent means "keep the defaults".
  bool has(const char* key) {
    seen_.insert(key);
    return obj_.contains(key);
  }
  Section child(const char* key) { return Section(obj_.at(key), name(key), file_); }
  /// An array of objects: each element as a Section named key[i].
  std::vector<Section> children(const char* key) {
    seen_.insert(key);
    const json& a = obj_.at(key);
    if (!a.is_array()) fail(name(key), "expected an array of objects");
    std::vector<Section> out;
    for (std::size_t i = 0; i < a.size(); ++i)
      out.emplace_back(a[i], name(key) + "[" + std::to_string(i) + "]", file_);
    return out;
  }

  void finish() const {
    for (const auto& [k, v] : obj_.items())
      if (!seen_.count(k)) fail(name(k.c_str()), "unknown key");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(file_ + ": " + key + ": " + what);
  }
  std::string name(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  const json& obj_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> seen_;
};

void read_server(Section s, ServerSettings& c) {
  s.get("bind", c.bind);
  s.get("port", c.port);
  s.get("data_dir", c.data_dir);
  s.get("archive", c.archive);
  s.get("log_level", c.log_level);
  s.get("log_format", c.log_format);
  s.get("pace", c.pace);
  s.get("body_limit_bytes", c.body_limit_bytes);
  s.get("request_timeout_s", c.request_timeout_s);
  s.get("allowed_origins", c.allowed_origins);
  s.get("web_root", c.web_root);
  s.get("max_connections", c.max_connections);
  s.get("job_memory_budget_bytes", c.job_memory_budget_bytes);
  s.finish();
  if (c.max_connections < 1) s.fail(s.name("max_connections"), "must be at least 1");
  if (c.job_memory_budget_bytes < (std::size_t{16} << 20))
    s.fail(s.name("job_memory_budget_bytes"), "must be at least 16 MiB (16777216)");

  if (c.port < 0 || c.port > 65535) s.fail(s.name("port"), "must be 0..65535");
  static const std::set<std::string> levels{"trace", "debug", "info", "warn", "error", "off"};
  if (!levels.count(c.log_level)) s.fail(s.name("log_level"), "unknown level " + c.log_level);
  if (c.log_format != "text" && c.log_format != "json")
    s.fail(s.name("log_format"), "expected text or json");
  if (c.body_limit_bytes < 1024) s.fail(s.name("body_limit_bytes"), "must be at least 1024");
  if (!(c.request_timeout_s > 0 && c.request_timeout_s <= 3600))
    s.fail(s.name("request_timeout_s"), "must be in (0, 3600] s");
}

void read_table(Section s, TableSettings& t) {
  s.get("name", t.name);
  s.finish();
  try {
    storage::validate_table_name(t.name);
  } catch (const std::invalid_argument& e) {
    s.fail(s.name("name"), e.what());
  }
}

void read_udp(Section s, UdpLinkSettings& u) {
  s.get("unit", u.unit);
  s.get("local", u.local);
  s.get("unit_id", u.unit_id);
  s.get("max_missed", u.max_missed);
  s.get("reply_timeout_us", u.reply_timeout_us);
  s.get("lockstep_timeout_ms", u.lockstep_timeout_ms);
  s.get("retransmit_ms", u.retransmit_ms);
  s.get("handshake_timeout_ms", u.handshake_timeout_ms);
  s.finish();
  for (const char* k : {"unit", "local"}) {
    try {
      (void)io::Endpoint::parse(std::string(k) == "unit" ? u.unit : u.local);
    } catch (const std::exception& e) {
      s.fail(s.name(k), e.what());
    }
  }
  if (u.max_missed < 1) s.fail(s.name("max_missed"), "must be >= 1");
  if (!(u.reply_timeout_us > 0)) s.fail(s.name("reply_timeout_us"), "must be > 0");
  if (!(u.retransmit_ms > 0 && u.lockstep_timeout_ms >= u.retransmit_ms))
    s.fail(s.name("retransmit_ms"), "must be > 0 and at most lockstep_timeout_ms");
  if (!(u.handshake_timeout_ms > 0)) s.fail(s.name("handshake_timeout_ms"), "must be > 0");
}

io::ChannelMap read_channels(std::vector<Section> chans, Section& parent) {
  io::ChannelMap map;
  if (chans.empty() || chans.size() > io::ChannelMap::kMaxChannels)
    parent.fail(parent.name("channels"), "expected 1 to 32 channels");
  for (Section& c : chans) {
    io::ChannelCalibration cal;
    std::string quantity, over = "fault";
    c.get("quantity", quantity);
    c.get("gain_si_per_v", cal.gain_si_per_v);
    c.get("offset_si", cal.offset_si);
    c.get_band("range_v", cal.min_v, cal.max_v);
    c.get("over_range", over);
    c.finish();
    // Read as strings (a channel must name its quantity: absent is refused, not "none"),
    // checked against the tables.
    if (!io::parse_quantity(quantity, cal.quantity))
      c.fail(c.name("quantity"),
             "expected " + choices<io::Quantity>() + ", got \"" + quantity + "\"");
    if (!io::parse_over_range(over, cal.over_range))
      c.fail(c.name("over_range"),
             "expected " + choices<io::OverRange>() + ", got \"" + over + "\"");
    map.add(cal);
  }
  try {
    map.validate();
  } catch (const std::invalid_argument& e) {
    parent.fail(parent.name("channels"), e.what());
  }
  return map;
}

void read_plant(Section s, plant::PlantParams& p, PlantIoSettings& io) {
  s.get("kind", io.kind);
  if (io.kind != "simulated" && io.kind != "udp")
    s.fail(s.name("kind"), "expected simulated or udp, got \"" + io.kind + "\"");
  if (s.has("udp")) read_udp(s.child("udp"), io.udp);
  if (s.has("channels")) io.channels = read_channels(s.children("channels"), s);
  s.get("dt_s", p.dt_s);
  if (s.has("hydraulic")) {
    Section h = s.child("hydraulic");
    auto& c = p.hydraulic;
    h.get("area_m2", c.area_m2);
    h.get("bulk_modulus_pa", c.bulk_modulus_pa);
    h.get("discharge_coeff", c.discharge_coeff);
    h.get("port_gradient_m", c.port_gradient_m);
    h.get("fluid_density_kg_m3", c.fluid_density_kg_m3);
    h.get("supply_pressure_pa", c.supply_pressure_pa);
    h.get("return_pressure_pa", c.return_pressure_pa);
    h.get("chamber_volume_m3", c.chamber_volume_m3);
    h.get("rod_damping_ns_m", c.rod_damping_ns_m);
    h.get("rod_mass_kg", c.rod_mass_kg);
    h.get("spool_time_constant_s", c.spool_time_constant_s);
    h.get("spool_gain_m_v", c.spool_gain_m_v);
    h.get("valve_input_limit_v", c.valve_input_limit_v);
    h.get("leak_cross_m3_s_pa", c.leak_cross_m3_s_pa);
    h.get("leak_bearing1_m3_s_pa", c.leak_bearing1_m3_s_pa);
    h.get("leak_bearing2_m3_s_pa", c.leak_bearing2_m3_s_pa);
    h.get("bearing1_pressure_pa", c.bearing1_pressure_pa);
    h.get("bearing2_pressure_pa", c.bearing2_pressure_pa);
    h.get("orifice_transition_pa", c.orifice_transition_pa);
    h.get("cavitation_pressure_pa", c.cavitation_pressure_pa);
    h.finish();
    for (double v :
         {c.area_m2, c.bulk_modulus_pa, c.discharge_coeff, c.port_gradient_m, c.fluid_density_kg_m3,
          c.supply_pressure_pa, c.chamber_volume_m3, c.rod_mass_kg, c.spool_time_constant_s,
          c.spool_gain_m_v, c.valve_input_limit_v})
      if (!(v > 0)) h.fail(h.name("*"), "physical parameters must be positive");
  }
  if (s.has("structure")) {
    Section st = s.child("structure");
    auto& c = p.structure;
    st.get("table_mass_kg", c.table_mass_kg);
    st.get("storeys", c.storeys);
    st.get("storey_mass_kg", c.storey_mass_kg);
    st.get("storey_stiffness_n_m", c.storey_stiffness_n_m);
    st.get("modal_damping_ratio", c.modal_damping_ratio);
    st.get("rail_friction_n", c.rail_friction_n);
    st.get("rail_friction_velocity_m_s", c.rail_friction_velocity_m_s);
    st.finish();
    if (c.storeys < 0 || c.storeys > plant::kMaxStoreys)
      st.fail(st.name("storeys"), "must be 0.." + std::to_string(plant::kMaxStoreys));
    if (!(c.table_mass_kg > 0)) st.fail(st.name("table_mass_kg"), "must be positive");
    if (c.storeys > 0 && !(c.storey_mass_kg > 0 && c.storey_stiffness_n_m > 0))
      st.fail(st.name("storey_mass_kg"), "storey mass and stiffness must be positive");
    if (c.modal_damping_ratio < 0 || c.modal_damping_ratio >= 1)
      st.fail(st.name("modal_damping_ratio"), "must be in [0, 1)");
  }
  if (s.has("sensors")) {
    Section se = s.child("sensors");
    auto& c = p.sensors;
    se.get("accel_gain_m_s2_v", c.accel_gain_m_s2_v);
    se.get("displacement_gain_m_v", c.displacement_gain_m_v);
    se.get("pressure_gain_pa_v", c.pressure_gain_pa_v);
    se.get("spool_gain_m_v", c.spool_gain_m_v);
    se.get("valve_gain_v_v", c.valve_gain_v_v);
    se.get("force_gain_n_v", c.force_gain_n_v);
    se.get("noise_rms_v", c.noise_rms_v);
    se.finish();
    if (c.noise_rms_v < 0) se.fail(se.name("noise_rms_v"), "must be >= 0");
  }
  s.finish();
  if (!(p.dt_s > 0 && p.dt_s <= 1e-2)) s.fail(s.name("dt_s"), "must be in (0, 0.01] s");
}

void read_identification(Section s, sysid::IdentificationSettings& c) {
  s.get("blocks", c.blocks);
  s.get("block_duration_s", c.block_duration_s);
  s.get_band("band_hz", c.band_lo_hz, c.band_hi_hz);
  s.get("amplitude_v", c.amplitude_v);
  s.get("estimator", c.estimator);
  s.get("duty_cycle", c.duty_cycle);
  s.get("coherence_floor", c.coherence_floor);
  s.get("seed", c.seed);
  s.get("excitation", c.excitation);
  s.get("shaped_corner_hz", c.shaped_corner_hz);
  s.get("rest_duration_s", c.rest_duration_s);
  s.get("auto_h1_bias_threshold", c.auto_h1_bias_threshold);
  s.finish();
  if (!(c.shaped_corner_hz > 0)) s.fail(s.name("shaped_corner_hz"), "must be > 0");
  if (!(c.rest_duration_s >= 0 && c.rest_duration_s <= 60))
    s.fail(s.name("rest_duration_s"), "must be in [0, 60] s");
  if (!(c.auto_h1_bias_threshold > 0 && c.auto_h1_bias_threshold <= 1))
    s.fail(s.name("auto_h1_bias_threshold"), "must be in (0, 1]");
  if (c.blocks < 1) s.fail(s.name("blocks"), "must be >= 1");
  if (!(c.block_duration_s > 0)) s.fail(s.name("block_duration_s"), "must be > 0");
  if (!(c.band_lo_hz > 0 && c.band_hi_hz > c.band_lo_hz))
    s.fail(s.name("band_hz"), "expected 0 < low < high");
  if (!(c.duty_cycle > 0 && c.duty_cycle <= 1)) s.fail(s.name("duty_cycle"), "must be in (0, 1]");
}

void read_controller(Section s, ControllerDefaults& c) {
  s.get("variant", c.variant);
  if (s.has("tvc_gains")) {
    Section g = s.child("tvc_gains");
    g.get("kd", c.tvc_gains.kd);
    g.get("kv", c.tvc_gains.kv);
    g.get("ka", c.tvc_gains.ka);
    g.finish();
  }
  s.get("velocity_crossover_hz", c.velocity_crossover_hz);
  s.get("fade_in_s", c.fade_in_s);
  s.get("fade_out_s", c.fade_out_s);
  s.get("rest_tolerance", c.rest_tolerance);
  if (s.has("if_shaping")) {
    Section g = s.child("if_shaping");
    auto& f = c.if_shaping;
    g.get("advance_samples", f.advance_samples);
    g.get("smoothing_rel_halfwidth", f.smoothing_rel_halfwidth);
    g.get("smoothing_from_hz", f.smoothing_from_hz);
    g.get("coherence_weighted", f.coherence_weighted);
    g.get("fit_order", f.fit_order);
    g.get("f2_reference_velocity", f.f2_reference_velocity);
    g.finish();
    try {
      control::validate(f);
    } catch (const std::invalid_argument& e) {
      g.fail(g.name("if_shaping"), e.what());
    }
  }
  s.finish();
  if (c.fade_in_s < 0 || c.fade_out_s < 0) s.fail(s.name("fade_in_s"), "fades must be >= 0");
  if (!(c.rest_tolerance >= 0 && c.rest_tolerance <= 1))
    s.fail(s.name("rest_tolerance"), "must be in [0, 1]");
}

void read_interlocks(Section s, rt::InterlockLimits& c) {
  s.get("stroke_limit_m", c.stroke_limit_m);
  s.get("velocity_limit_m_s", c.velocity_limit_m_s);
  s.get("pressure_min_pa", c.pressure_min_pa);
  s.get("pressure_max_pa", c.pressure_max_pa);
  s.get("saturation_time_s", c.saturation_time_s);
  s.get("rms_window_s", c.rms_window_s);
  s.get("frozen_cycles", c.frozen_cycles);
  s.get("deadline_miss_cycles", c.deadline_miss_cycles);
  s.get("abort_fade_s", c.abort_fade_s);
  s.get("stop_accel_limit_m_s2", c.stop_accel_limit_m_s2);
  s.finish();
  if (!(c.stroke_limit_m > 0)) s.fail(s.name("stroke_limit_m"), "must be > 0");
  if (!(c.stop_accel_limit_m_s2 > 0) || !std::isfinite(c.stop_accel_limit_m_s2))
    s.fail(s.name("stop_accel_limit_m_s2"), "must be finite and > 0");
  if (!(c.abort_fade_s > 0)) s.fail(s.name("abort_fade_s"), "must be > 0");
}

void read_io_unit(Section s, IoUnitSettings& c) {
  s.get("unit_id", c.unit_id);
  s.get("watchdog_ms", c.watchdog_ms);
  s.get("ramp_ms", c.ramp_ms);
  s.get("lockstep_timeout_ms", c.lockstep_timeout_ms);
  s.finish();
  if (!(c.watchdog_ms > 0)) s.fail(s.name("watchdog_ms"), "must be > 0");
  if (!(c.ramp_ms > 0)) s.fail(s.name("ramp_ms"), "must be > 0");
  if (!(c.lockstep_timeout_ms > 0)) s.fail(s.name("lockstep_timeout_ms"), "must be > 0");
}

void read_telemetry(Section s, TelemetrySettings& c) {
  s.get("frame_rate_hz", c.frame_rate_hz);
  s.get("max_sample_rate_hz", c.max_sample_rate_hz);
  s.get("client_queue_frames", c.client_queue_frames);
  s.finish();
  if (!(c.frame_rate_hz >= 1 && c.frame_rate_hz <= 100))
    s.fail(s.name("frame_rate_hz"), "must be in [1, 100]");
  if (c.client_queue_frames < 1) s.fail(s.name("client_queue_frames"), "must be >= 1");
}

}  // namespace

Config load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path);
}

Config parse_config(std::string_view text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  Config c;
  c.source_file = path;
  Section top(doc, "", path);
  if (top.has("server")) read_server(top.child("server"), c.server);
  if (top.has("table")) read_table(top.child("table"), c.table);
  if (top.has("plant")) read_plant(top.child("plant"), c.plant, c.plant_io);
  if (top.has("io_unit")) read_io_unit(top.child("io_unit"), c.io_unit);
  if (top.has("identification")) read_identification(top.child("identification"), c.identification);
  if (top.has("controller")) read_controller(top.child("controller"), c.controller);
  if (top.has("interlocks")) read_interlocks(top.child("interlocks"), c.interlocks);
  if (top.has("telemetry")) read_telemetry(top.child("telemetry"), c.telemetry);
  top.finish();
  c.interlocks.valve_limit_v = c.plant.hydraulic.valve_input_limit_v;
  validate_config(c);
  return c;
}

void validate_config(const Config& c) {
  const std::string file = c.source_file.empty() ? "(defaults)" : c.source_file;
  const double end_stop = c.plant.hydraulic.end_stop_m();
  if (c.interlocks.stroke_limit_m >= end_stop) {
    std::ostringstream m;
    m << file << ": interlocks.stroke_limit_m: " << c.interlocks.stroke_limit_m
      << " m must lie inside the end stops at +/-" << end_stop << " m (v0/Aw)";
    throw std::runtime_error(m.str());
  }
  try {
    c.interlocks.validate(end_stop, c.plant.dt_s);  // the engine's own rules, all of them
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  const double nyquist = 0.5 / c.plant.dt_s;
  if (c.identification.band_hi_hz >= nyquist)
    throw std::runtime_error(file + ": identification.band_hz: upper edge above Nyquist");
}

}  // namespace shakelab::server

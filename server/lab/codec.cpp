#include "server/lab/codec.hpp"

#include <nlohmann/json.hpp>

#include "api/mapping.hpp"

namespace shakelab::server::lab {
using nlohmann::json;

std::string hydraulics_document(const sysid::HydraulicEstimate& h) {
  return json{{"area_m2", h.area_m2},
              {"bulk_modulus_pa", h.bulk_modulus_pa},
              {"flow_gain", h.flow_gain},
              {"rod_damping_ns_m", h.rod_damping_ns_m},
              {"rod_mass_kg", h.rod_mass_kg},
              {"spool_gain_m_v", h.spool_gain_m_v},
              {"spool_time_constant_s", h.spool_time_constant_s},
              {"fit_residual_rel", h.fit_residual_rel},
              {"condition_number", h.condition_number}}
      .dump();
}

sysid::HydraulicEstimate parse_hydraulics(const std::string& doc) {
  const json j = json::parse(doc);
  sysid::HydraulicEstimate h;
  h.area_m2 = j.at("area_m2").get<double>();
  h.bulk_modulus_pa = j.at("bulk_modulus_pa").get<double>();
  h.flow_gain = j.at("flow_gain").get<double>();
  h.rod_damping_ns_m = j.at("rod_damping_ns_m").get<double>();
  h.rod_mass_kg = j.at("rod_mass_kg").get<double>();
  h.spool_gain_m_v = j.at("spool_gain_m_v").get<double>();
  h.spool_time_constant_s = j.at("spool_time_constant_s").get<double>();
  h.fit_residual_rel = j.value("fit_residual_rel", 0.0);
  h.condition_number = j.value("condition_number", 0.0);
  return h;
}

std::string quality_document(const sysid::IdentificationQuality& q) {
  json j = {{"min_coherence_in_band", q.min_coherence_in_band},
            {"mean_coherence_in_band", q.mean_coherence_in_band},
            {"band_lo_hz", q.band_lo_hz},
            {"band_hi_hz", q.band_hi_hz},
            {"low_coherence_bins", q.low_coherence_bins}};
  j.update(api::quality_details_json(q));
  return j.dump();
}

sysid::IdentificationQuality parse_quality(const std::string& doc) {
  const json j = json::parse(doc);
  sysid::IdentificationQuality q;
  q.min_coherence_in_band = j.at("min_coherence_in_band").get<double>();
  q.mean_coherence_in_band = j.at("mean_coherence_in_band").get<double>();
  q.band_lo_hz = j.at("band_lo_hz").get<double>();
  q.band_hi_hz = j.at("band_hi_hz").get<double>();
  q.low_coherence_bins = j.at("low_coherence_bins").get<int>();
  api::quality_details_from_json(j, q);
  return q;
}

storage::Spectra to_spectra(const sysid::IdentificationResult& r) {
  storage::Spectra s;
  s.real["freq_hz"] = r.response.freq_hz;
  s.real["coherence"] = r.response.coherence;
  s.complex["af"] = r.response.af;
  s.complex["frf"] = r.response.frf;
  s.complex["if"] = r.response.inv;
  s.real["voltage_freq_hz"] = r.voltage_response.freq_hz;
  s.real["voltage_coherence"] = r.voltage_response.coherence;
  s.complex["voltage_frf"] = r.voltage_response.frf;
  s.complex["voltage_af"] = r.voltage_response.af;
  s.complex["voltage_if"] = r.voltage_response.inv;
  return s;
}

void from_spectra(const storage::Spectra& s, sysid::IdentificationResult& r) {
  auto real = [&](const char* n) {
    auto it = s.real.find(n);
    return it == s.real.end() ? std::vector<double>{} : it->second;
  };
  auto cplx = [&](const char* n) {
    auto it = s.complex.find(n);
    return it == s.complex.end() ? std::vector<std::complex<double>>{} : it->second;
  };
  r.response.freq_hz = real("freq_hz");
  r.response.coherence = real("coherence");
  r.response.af = cplx("af");
  r.response.frf = cplx("frf");
  r.response.inv = cplx("if");
  r.voltage_response.freq_hz = real("voltage_freq_hz");
  r.voltage_response.coherence = real("voltage_coherence");
  r.voltage_response.frf = cplx("voltage_frf");
  r.voltage_response.af = cplx("voltage_af");
  r.voltage_response.inv = cplx("voltage_if");
}

}  // namespace shakelab::server::lab

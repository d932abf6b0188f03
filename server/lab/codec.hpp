#pragma once
/// @file How the lab stores engine results in the archive and reads them back: hydraulic
/// parameters and quality as JSON documents (every field, exactly), spectra as named vectors.
#include <string>

#include "engine/sysid/identification_result.hpp"
#include "storage/identification_repository.hpp"

namespace shakelab::server::lab {

std::string hydraulics_document(const sysid::HydraulicEstimate& h);
sysid::HydraulicEstimate parse_hydraulics(const std::string& doc);
std::string quality_document(const sysid::IdentificationQuality& q);
sysid::IdentificationQuality parse_quality(const std::string& doc);

storage::Spectra to_spectra(const sysid::IdentificationResult& r);
/// Rebuilds the responses of an identification from its archived spectra.
void from_spectra(const storage::Spectra& s, sysid::IdentificationResult& r);

}  // namespace shakelab::server::lab

#pragma once
/// @file A specification's reference as the loop will play it: samples at the control period
/// (before the level is applied) and the band used for its drift-free integration.
#include <vector>

#include "api/spec.hpp"

namespace shakelab::server::lab {

struct BuiltReference {
  std::vector<double> a_m_s2;  ///< at dt_s, level NOT applied
  double band_lo_hz = 0.1;
  double band_hi_hz = 100.0;
};

/// Throws std::invalid_argument on a reference the engine cannot build.
BuiltReference build_reference(const api::SpecDocument& spec, double dt_s);

/// Figures of the reference with the spec's level applied, for the physics check and the
/// spec's reference_summary.
api::ReferenceSummary summarize(const api::SpecDocument& spec, const BuiltReference& ref,
                                double dt_s);

}  // namespace shakelab::server::lab

namespace shakelab::server::lab {
/// An open-loop drive at the control period (resampled when the file has another step).
std::vector<double> drive_at(const api::OpenLoopDrive& drive, double dt_s);
}  // namespace shakelab::server::lab

#pragma once
/// @file A specification in the engine's terms: its reference as a jobs::ReferenceSpec, the
/// inputs of a run of it, and its reference summary from the engine's figures. The engine
/// (engine/jobs/reference) owns how a reference is sampled and integrated; this only maps the
/// contract's types onto it. Not real-time code.
#include "api/spec.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/reference.hpp"

namespace shakelab::api {

[[nodiscard]] jobs::ReferenceSpec to_engine(const Reference& reference);

/// The spec's reference at dt_s (jobs::build_reference); an open_loop spec without one gets a
/// zero reference as long as its drive.
[[nodiscard]] jobs::BuiltReference built_reference(const SpecDocument& spec, double dt_s);

/// A run of `spec` at dt_s: reference and its integration band, controller, level; for
/// open_loop the drive at dt_s. Fades and interlock limits are the server's to add.
[[nodiscard]] jobs::RunInputs run_inputs(const SpecDocument& spec, double dt_s);

/// Figures of the reference as it will be played (level applied), for the physics check and
/// the spec's reference_summary.
[[nodiscard]] ReferenceSummary reference_summary(const SpecDocument& spec, double dt_s);

}  // namespace shakelab::api

#pragma once
/// @file A specification in the engine's terms: its reference as a jobs::ReferenceSpec, the
/// inputs of a run of it, and its reference summary from the engine's figures. The engine
/// (engine/jobs/reference) owns how a reference is sampled and integrated; this only maps the
/// contract's types onto it. Not real-time code.
#include "api/spec.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/reference.hpp"

namespace shakelab::api {

/// `limits` and `level_db` give the envelope a record's automatic conditioning must fit
/// (stroke, velocity, margin) at the level it is played.
[[nodiscard]] jobs::ReferenceSpec to_engine(const Reference& reference, const SpecLimits& limits,
                                            double level_db);

/// The spec's reference at dt_s (jobs::build_reference), conditioned for the spec's level; an
/// open_loop spec without one gets a zero reference as long as its drive.
[[nodiscard]] jobs::BuiltReference built_reference(const SpecDocument& spec, double dt_s,
                                                   const SpecLimits& limits);

/// A run of `spec` at dt_s: reference and its integration band, controller, level; for
/// open_loop the drive at dt_s. A conditioned record (rest to rest) takes the seismic path:
/// the rigid-mass impedance below the identified band and Eq 19's velocity term from the
/// reference. Fades and interlock limits are the server's to add.
[[nodiscard]] jobs::RunInputs run_inputs(const SpecDocument& spec, double dt_s,
                                         const SpecLimits& limits);

/// Figures of the reference as it will be played (level applied), for the physics check and
/// the spec's reference_summary (with what the conditioning did and cost).
[[nodiscard]] ReferenceSummary reference_summary(const SpecDocument& spec, double dt_s,
                                                 const SpecLimits& limits);
/// The same for a reference already built (at the spec's own level) played at `level_db`.
[[nodiscard]] ReferenceSummary reference_summary(const SpecDocument& spec,
                                                 const jobs::BuiltReference& ref, double level_db,
                                                 double dt_s);

}  // namespace shakelab::api

#pragma once
/// @file Turns what an operator asked for (a reference, a controller, an identification) into
/// a prepared rt::Job the loop can execute, and a finished job's recording back into results.
/// The one place that composes signal/, sysid/, control/ and rt/: the server's orchestrator and
/// `shakelab reproduce` both build their jobs here, so a run in the service and a run in the
/// reproduction are the same run. Not RT-safe (it allocates and runs FFTs).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/control/controller_config.hpp"
#include "engine/control/drive.hpp"
#include "engine/jobs/played_reference.hpp"
#include "engine/jobs/run_metrics.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/rt/job.hpp"
#include "engine/sysid/identification_record.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::jobs {

/// Everything a test run needs besides the plant.
struct RunInputs {
  /// Reference acceleration at the control period dt_s, WITHOUT the level applied (the job's
  /// level_scale applies it, so the fades and the abort path scale it too).
  std::vector<double> a_ref_m_s2;
  /// A conditioned record as the user gave it, before conditioning (BuiltReference::a_given_m_s2,
  /// a_ref's length and period, level NOT applied): the run's as-given figures are against it.
  /// Empty when a_ref_m_s2 is the reference as given.
  std::vector<double> a_given_m_s2;
  /// Band of the reference, for the drift-free integration of d_ref and v_ref.
  double band_lo_hz = 0.5;
  double band_hi_hz = 100.0;
  /// The reference starts and ends at rest (signal::rest_to_rest_taper, e.g. a conditioned
  /// record): d_ref and v_ref are then its exact integrals from rest, which is the motion the
  /// acceleration implies for a table starting at rest. A band-limited integral drops the
  /// record's mean displacement and its slowest content, so d_ref(0) != 0 and the TVC's
  /// displacement term would pull the table away from the motion the drive produces (about
  /// 1 % of El Centro's rms error below 0.5 Hz, measured).
  bool rest_to_rest = false;
  /// fl/fl_tvc: below the band the identification resolves, use the rigid-mass impedance fitted
  /// to its good lines (control/low_frequency_if.hpp) instead of the coherence-shrunk IF.
  bool low_frequency_model = false;
  control::ControllerConfig controller;
  /// For classical iterations after the first and for open_loop: the voltage drive to play.
  std::vector<double> drive_v;
  /// For fl/fl_tvc: a drive Aw dP_des/dt (N/s, unit level, a_ref's length) to play instead of
  /// IF x FFT(a_ref), e.g. one refined by pre-runs (control/drive_refinement.hpp).
  std::vector<double> fl_drive_n_s;
  double level_scale = 1.0;
  /// Fades of the played reference (issue 19, played_reference()): a reference that already
  /// rests at both ends is played as given; any other is faded rest-to-rest over the larger
  /// of the two (signal::rest_to_rest_taper: the displacement is faded and the acceleration
  /// re-derived, so velocity and displacement end at rest too). The loop adds no fade of its
  /// own to a run. Open-loop drives are never faded.
  double fade_in_s = 0.0;
  double fade_out_s = 0.0;
  /// "At rest" for played_reference(): |a| and |v| at both ends (v integrated from rest) within
  /// this fraction of their peaks. The final displacement is a position, not motion: reported,
  /// not required to be 0. 2 %: the TVC's drift-free references absorb a residual velocity of a
  /// few percent of the peak (a log sweep from 1 Hz with its own 0.5 s tapers ends at 1.0 %); a
  /// fade is for references that start or end moving.
  double rest_tolerance = 0.02;
  rt::InterlockLimits limits;
};

/// The known quantities a controller may use (v0, Ps, PR, valve limit, dt, Aw nominal for the
/// recorded dp): a lab knows them by construction. The rest comes from the identification.
/// The last five are data-sheet figures a stop falls back on when a job has no
/// identification (an identification job, an open-loop record).
struct KnownPlant {
  double dt_s = 1e-4;
  double chamber_volume_m3 = 8.86e-4;
  double supply_pressure_pa = 28e6;
  double return_pressure_pa = 0.0;
  double valve_limit_v = 10.0;
  double end_stop_m = 0.1502;  ///< v0/Aw of the actuator's data sheet
  double piston_area_m2 = 5.9e-3;
  double moving_mass_kg = 5080.0;            ///< table, rod and specimen
  double valve_velocity_gain_m_s_v = 0.226;  ///< no-load table velocity per servovalve volt
  double spool_time_constant_s = 0.01;
  double bulk_modulus_pa = 1.5e9;
  static KnownPlant from(const plant::PlantParams& p);
  /// The stop's plant model from these figures alone.
  [[nodiscard]] rt::StopModel stop_model() const;
};

/// How a variant convolves a drive with an inverse response: circularly over the block (the
/// paper), or linearly, zero-padded (improved: no wrap of the response tail back to t = 0).
[[nodiscard]] control::DriveConvolution convolution_of(control::Variant variant);

/// The stop's plant model from an identification (FL and classical jobs): Aw, tau and the
/// velocity gain C_sp g sqrt((Ps - PR)/2) / Aw from the hydraulic estimate; the moving mass
/// from the IF's free-mass asymptote (median of 1/|AF| over the 0.5-2 Hz bins whose coherence
/// reaches the identification's floor), else the data sheet's.
[[nodiscard]] rt::StopModel stop_model_from(const sysid::IdentificationResult& ident,
                                            const KnownPlant& known);

/// A run job: reference -> drive (FL: IF x FFT(a_ref); classical: voltage IF x FFT(a_ref) or
/// the given drive; open loop: the drive) -> setpoints, controller, limits. `ident` is needed
/// for every kind but open_loop. Throws std::invalid_argument on inconsistent inputs.
/// The reference is played as played_reference() says (FL and classical kinds); `played`, when
/// given, receives it.
std::unique_ptr<rt::Job> build_run_job(const RunInputs& in, const KnownPlant& known,
                                       const sysid::IdentificationResult* ident, std::uint64_t id,
                                       PlayedReference* played = nullptr);

/// An identification job: the excitation of Section 3.2.1 played open loop, recording the
/// signals the post-processing needs. The stroke interlock still applies.
std::unique_ptr<rt::Job> build_identification_job(const sysid::IdentificationSettings& s,
                                                  const KnownPlant& known,
                                                  const rt::InterlockLimits& limits,
                                                  std::uint64_t id);

/// The identification record the post-processing reads, from a finished identification job.
sysid::IdentificationRecord identification_record(const rt::Job& job,
                                                  const sysid::IdentificationSettings& s);

}  // namespace shakelab::jobs

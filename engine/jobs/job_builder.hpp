#pragma once
/// @file Turns what an operator asked for (a reference, a controller, an identification) into
/// a prepared rt::Job the loop can execute, and a finished job's recording back into results.
/// The one place that composes signal/, sysid/, control/ and rt/: the server's orchestrator and
/// `shakelab reproduce` both build their jobs here, so a run in the service and a run in the
/// reproduction are the same run. Not RT-safe (it allocates and runs FFTs).
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/control/controller_config.hpp"
#include "engine/control/drive.hpp"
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
  /// Band of the reference, for the drift-free integration of d_ref and v_ref.
  double band_lo_hz = 0.5;
  double band_hi_hz = 100.0;
  control::ControllerConfig controller;
  /// For classical iterations after the first and for open_loop: the voltage drive to play.
  std::vector<double> drive_v;
  double level_scale = 1.0;
  double fade_in_s = 0.0;
  double fade_out_s = 0.0;
  rt::InterlockLimits limits;
};

/// The known quantities a controller may use (v0, Ps, PR, valve limit, dt, Aw nominal for the
/// recorded dp): a lab knows them by construction. The rest comes from the identification.
struct KnownPlant {
  double dt_s = 1e-4;
  double chamber_volume_m3 = 8.86e-4;
  double supply_pressure_pa = 28e6;
  double return_pressure_pa = 0.0;
  double valve_limit_v = 10.0;
  double end_stop_m = 0.1502;  ///< v0/Aw of the actuator's data sheet
  static KnownPlant from(const plant::PlantParams& p);
};

/// How a variant convolves a drive with an inverse response: circularly over the block (the
/// paper), or linearly, zero-padded (improved: no wrap of the response tail back to t = 0).
[[nodiscard]] control::DriveConvolution convolution_of(control::Variant variant);

/// A run job: reference -> drive (FL: IF x FFT(a_ref); classical: voltage IF x FFT(a_ref) or
/// the given drive; open loop: the drive) -> setpoints, controller, limits. `ident` is needed
/// for every kind but open_loop. Throws std::invalid_argument on inconsistent inputs.
std::unique_ptr<rt::Job> build_run_job(const RunInputs& in, const KnownPlant& known,
                                       const sysid::IdentificationResult* ident, std::uint64_t id);

/// An identification job: the excitation of Section 3.2.1 played open loop, recording the
/// signals the post-processing needs. The stroke interlock still applies.
std::unique_ptr<rt::Job> build_identification_job(const sysid::IdentificationSettings& s,
                                                  const KnownPlant& known,
                                                  const rt::InterlockLimits& limits,
                                                  std::uint64_t id);

/// The identification record the post-processing reads, from a finished identification job.
sysid::IdentificationRecord identification_record(const rt::Job& job,
                                                  const sysid::IdentificationSettings& s);

/// RMS acceleration error in one frequency band.
struct BandError {
  double lo_hz = 0.0;
  double hi_hz = 0.0;
  double rms_m_s2 = 0.0;
};

/// Figures of a finished run, over its tracking phase (settle phases excluded).
struct RunMetrics {
  double accel_error_rms_m_s2 = 0.0;
  double accel_error_peak_m_s2 = 0.0;
  double accel_error_rms_rel = 0.0;  ///< rms(err) / rms(aref)
  double peak_displacement_m = 0.0;
  double peak_velocity_m_s = 0.0;  ///< from the recorded displacement (central difference)
  double peak_accel_m_s2 = 0.0;
  double reference_peak_accel_m_s2 = 0.0;
  double duration_s = 0.0;       ///< tracking time executed
  std::vector<BandError> bands;  ///< per-band RMS error (Parseval over the tracking phase)
};

/// Metrics of the job's tracking phase. The bands are 0-1, 1-10, 10-40, 40-80, 80-200 Hz.
RunMetrics run_metrics(const rt::Job& job, double dt_s);

}  // namespace shakelab::jobs

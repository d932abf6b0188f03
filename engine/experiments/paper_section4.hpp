#pragma once
/// @file The paper's Section 4 end to end on the simulated plant, as one library call (no file
/// I/O, no JSON): identify without and with noise (Section 3.2), then the four FL(+TVC)
/// scenarios (4.1) and the classical method at its first and fifth iteration (4.2).
/// `shakelab reproduce` formats what this returns. Off-line (allocates; seconds of CPU).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/control/controller_config.hpp"
#include "engine/control/drive.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"
#include "engine/sysid/identification_result.hpp"

namespace shakelab::experiments {

struct Section4Options {
  plant::PlantParams plant;                      ///< Table 1
  sysid::IdentificationSettings identification;  ///< 16 x 20 s, 0.1-100 Hz, 20 mV (3.2.1)
  signal::RandomReferenceSpec reference;         ///< 1-80 Hz, 20 s, Hann, 25 m/s^2 peak (4.1)
  // The drift-free integration a_ref -> v_ref, d_ref takes the band jobs::integration_band
  // gives the reference (0.5-100 Hz for 1-80 Hz), as a spec's reference in the service does.
  int seeds = 1;                ///< independent repetitions (reference, excitation, noise)
  std::uint64_t base_seed = 1;  ///< seed of repetition i is base_seed + i
  control::TvcGains gains{1.0, 0.5, 0.25};      ///< Sections 4.1-4.2
  control::TvcGains high_gains{3.0, 2.0, 1.0};  ///< fourth set of 4.1
  double velocity_crossover_hz = 2.0;
  /// Also run every scenario with control::Variant::kImproved (Section4Result::improved_scenarios).
  bool improved = true;
  /// TVC gains recommended for the improved variant with noise (scenario
  /// fl_tvc_noise_recommended_gains of improved_scenarios, and the robustness table). With the
  /// TVC on the spool target the loop is about (C_sp F1/M)(Ka + Kv/s + Kd/s^2) e^{-1.5 s dt}/s:
  /// (1, 0.5, 0.25) crosses over at 209-344 Hz (M 5080-3080 kg) with >= 71 deg phase and
  /// >= 13.7 dB gain margin; (3, 2, 1) keeps only 16 deg / 1.7 dB and tracks worse (0.025 vs
  /// 0.015 m/s^2 with noise).
  control::TvcGains recommended_gains{1.0, 0.5, 0.25};
  /// Run the robustness table (other buildings, sine sweep, earthquake-like record, noise on).
  bool robustness = false;
  /// Fade-in/out of every run job (rt::Job). 0 for the paper's numbers: the Hann-windowed
  /// reference starts and ends at rest by itself.
  double fade_s = 0.0;
  int classical_iterations = 5;
  double classical_gain = 0.5;
  /// Stroke interlock: a run is stopped when |x measured| exceeds this (inside the end stops at
  /// v0/Aw = 150.2 mm), as the real-time loop's interlock would.
  double stroke_limit_m = 0.14;
  /// Keep full-rate time histories of the first repetition (figures). Memory ~60 MB.
  bool keep_histories = true;
  /// Which scenarios to run (all by default). Names as in ScenarioOutcome::name.
  std::vector<std::string> only;
};

enum class RunStatus { kCompleted, kAborted };
[[nodiscard]] const char* to_string(RunStatus s) noexcept;

/// Time histories of one run at the control rate (first repetition only). Index n is the
/// sample read at t_n = n dt, before the command of cycle n.
struct RunHistory {
  std::vector<double> a_m_s2;   ///< true table acceleration
  std::vector<double> x_m;      ///< true table displacement
  std::vector<double> u_v;      ///< valve command written at cycle n
  std::vector<double> spool_m;  ///< true spool position
  std::vector<double> y_des_m;  ///< Eq 19's demand (FL runs; empty otherwise)
  std::vector<double> dp_n_s;   ///< imposed Aw d(P1-P2)/dt over step n, true pressures
};

struct ScenarioOutcome {
  std::string name;         ///< fl_no_tvc, fl_tvc, fl_tvc_noise, fl_tvc_noise_high_gains,
                            ///< classical_iter1, classical_iter5
  double paper_m_s2 = 0.0;  ///< the paper's figure (0 if the paper gives none)
  /// RMS of a_ref - a over the samples run (the true acceleration: the simulator's output,
  /// as the paper's figures are), up to the stop when aborted. One entry per repetition.
  std::vector<double> accel_error_rms_m_s2;
  /// Same against the measured (noisy) acceleration.
  std::vector<double> accel_error_rms_measured_m_s2;
  std::vector<RunStatus> status;
  std::vector<std::string> abort_reason;  ///< "" or "stroke_limit"
  std::vector<double> stop_time_s;        ///< time of the stop (the duration if completed)
  std::vector<double> peak_displacement_m;
  std::vector<double> wall_time_s;
  RunHistory history;  ///< repetition 0, if keep_histories
  /// The drive actually played (dp_des for FL, u for classical), repetition 0.
  std::vector<double> drive;
};

/// One row of the robustness table: a changed building or reference, noise on (identification
/// with Hv and run), the same controller settings for every case (no retuning).
struct RobustnessCase {
  std::string name;  ///< e.g. storey_mass_x0.5, sine_sweep_1_80hz, earthquake_0.5g
  std::string description;
  ScenarioOutcome paper;                 ///< Variant::kPaper, gains (1, 0.5, 0.25)
  ScenarioOutcome improved;              ///< Variant::kImproved, gains (1, 0.5, 0.25)
  ScenarioOutcome improved_recommended;  ///< Variant::kImproved, recommended_gains
  double reference_peak_accel_m_s2 = 0.0;
  double reference_peak_displacement_m = 0.0;
};

struct HydraulicRow {
  std::string name;                   ///< Aw, beta, Cd_Ksv_sqrt_2_rho, Cp, mp, C_sp, tau_sp
  std::vector<double> identified;     ///< one per repetition
  double model = 0.0;                 ///< the plant's true value
  std::vector<double> rel_error_pct;  ///< 100 |id - model| / model
  double paper_rel_error_pct = 0.0;   ///< Table 2
};

struct IdentificationOutcome {
  sysid::IdentificationResult result;  ///< repetition 0
  std::vector<HydraulicRow> hydraulics;
  std::vector<double> wall_time_s;  ///< per repetition
  /// Analytical responses on result.response.freq_hz (engine/plant/linear_model).
  std::vector<std::complex<double>> af_model, frf_model, voltage_model;
};

struct Section4Result {
  Section4Options options;
  signal::ReferenceStats reference;  ///< repetition 0
  std::vector<double> a_ref_m_s2;    ///< repetition 0, full rate (if keep_histories)
  std::vector<double> d_ref_m, v_ref_m_s;
  IdentificationOutcome noise_free;                 ///< H1
  IdentificationOutcome noisy;                      ///< Hv
  std::vector<ScenarioOutcome> scenarios;           ///< control::Variant::kPaper
  std::vector<ScenarioOutcome> improved_scenarios;  ///< same names, control::Variant::kImproved
  std::vector<RobustnessCase> robustness;
  double dt_s = 1e-4;
};

/// The robustness table's references at dt_s: kind 1 a log sine sweep 1-80 Hz (10 m/s^2 above
/// 3 Hz, falling as f^2 below so the displacement stays about 28 mm), kind 2 an earthquake-like
/// record (band-limited 0.4-20 Hz gaussian noise under a 2 s rise / 6 s strong / exponential
/// decay envelope, scaled to a 0.5 g peak). Throws std::invalid_argument for other kinds.
[[nodiscard]] std::vector<double> robustness_reference(int kind, double duration_s, double dt_s,
                                                       std::uint64_t seed);

/// Runs everything. Every identification and run is a jobs plan (plan.hpp) executed pass by
/// pass with the loop's cycle code in this thread (rt::run_blocking): the reproduction and the
/// service run the same plans, the classical iterations included.
/// Throws std::invalid_argument on bad options.
[[nodiscard]] Section4Result run_paper_section4(const Section4Options& options);

}  // namespace shakelab::experiments

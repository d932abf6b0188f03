// The goals of issue 15, measured on the simulated plant through the engine's own job path
// (jobs::build_run_job + rt::run_blocking, as the service and `reproduce` run them): El Centro
// 1940 NS conditioned to full scale, and an earthquake-like synthetic record at 0.5 g, noise on
// in identification (Hv) and run, error against the TRUE table acceleration normalised by the
// reference rms, after 0, 1 and 2 low-level pre-runs that refine the drive; and the TRS/RRS
// ratio over 1-33 Hz. Prints figures; not a test (about a minute of CPU).
//
//   build/tests/bench/seismic_goals [--record elcentro|synthetic|both] [--levels -12,-6]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "engine/control/drive_refinement.hpp"
#include "engine/control/low_frequency_if.hpp"
#include "engine/experiments/paper_section4.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/prediction.hpp"
#include "engine/rt/job_runner.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/fft.hpp"
#include "engine/signal/reference.hpp"
#include "engine/signal/response_spectrum.hpp"
#include "engine/signal/stats.hpp"
#include "engine/sysid/identification.hpp"

using namespace shakelab;

namespace {

std::vector<double> read_at2(const std::string& path, double& dt) {
  std::ifstream f(path);
  std::string line;
  for (int i = 0; i < 3; ++i) std::getline(f, line);
  std::getline(f, line);
  std::size_t npts = 0;
  if (line.find("NPTS=") != std::string::npos)
    std::sscanf(line.c_str(), " NPTS= %zu, DT= %lf", &npts, &dt);
  else
    std::istringstream(line) >> npts >> dt;
  std::vector<double> a;
  double g;
  while (f >> g) a.push_back(g * 9.80665);
  return a;
}

struct Outcome {
  double rel_true = 0, rel_meas = 0;
  std::vector<double> band;  // rms of the true error per band
  std::vector<double> a_true, a_meas, aref, drive;
  bool completed = false;
};

const double kEdges[][2] = {{0, 0.1}, {0.1, 0.2}, {0.2, 0.5}, {0.5, 1},   {1, 3},
                            {3, 10},  {10, 30},   {30, 100},  {100, 5000}};

std::vector<double> band_rms(const std::vector<double>& e, double dt) {
  const std::size_t nfft = signal::next_fast_size(e.size());
  std::vector<double> b(nfft, 0.0);
  std::copy(e.begin(), e.end(), b.begin());
  signal::RealFft fft(nfft);
  std::vector<std::complex<double>> E(fft.bins());
  fft.forward(b.data(), E.data());
  const double df = 1.0 / (static_cast<double>(nfft) * dt);
  std::vector<double> out;
  for (const auto& ed : kEdges) {
    double p = 0;
    for (std::size_t k = 1; k < E.size(); ++k) {
      const double f = static_cast<double>(k) * df;
      if (f >= ed[0] && f < ed[1]) p += 2 * std::norm(E[k]);
    }
    out.push_back(std::sqrt(p / static_cast<double>(nfft) / static_cast<double>(e.size())));
  }
  return out;
}

bool g_run_noise = true;
bool g_rest = true;
bool g_lf = true;
bool g_vref = true;  // the service default (controller.if_shaping.f2_reference_velocity)

Outcome run(io::SimulatedPlant& plant, const jobs::RunInputs& in, const jobs::KnownPlant& known,
            const sysid::IdentificationResult& ident, std::uint64_t seed) {
  auto job = jobs::build_run_job(in, known, &ident, 1);
  plant.set_noise({g_run_noise, seed});
  plant.reset();
  rt::LoopConfig cfg;
  cfg.pacing = rt::Pacing::kFast;
  cfg.lock_memory = false;
  const auto st = rt::run_blocking(plant, *job, cfg);
  Outcome o;
  o.completed = st == rt::JobStatus::kCompleted;
  const auto& r = job->recording;  // the loop records the simulator's truth in a_true
  const std::size_t n = std::min(job->samples_executed, r.a_true.size());
  std::vector<double> et(n), em(n);
  o.aref.assign(r.aref.begin(), r.aref.begin() + n);
  o.a_meas.assign(r.a.begin(), r.a.begin() + n);
  o.a_true.assign(r.a_true.begin(), r.a_true.begin() + n);
  for (std::size_t i = 0; i < n; ++i) {
    et[i] = r.aref[i] - r.a_true[i];
    em[i] = r.err[i];
  }
  const double rr = signal::rms(o.aref);
  o.rel_true = signal::rms(et) / rr;
  o.rel_meas = signal::rms(em) / rr;
  o.band = band_rms(et, known.dt_s);
  for (auto& b : o.band) b /= rr;
  if (std::getenv("SEISMIC_TIME")) {
    std::printf("    error rms per 2 s:");
    for (std::size_t s0 = 0; s0 < n; s0 += 20000) {
      const std::size_t s1 = std::min(n, s0 + 20000);
      std::printf(" %.4f", signal::rms(std::span<const double>(et).subspan(s0, s1 - s0)));
    }
    std::printf("\n    x err (d_ref - x) rms per 2 s:");
    for (std::size_t s0 = 0; s0 < n; s0 += 20000) {
      double q = 0;
      const std::size_t s1 = std::min(n, s0 + 20000);
      for (std::size_t i = s0; i < s1; ++i)
        q += std::pow(job->setpoints[i].d_ref_m * in.level_scale - r.x[i], 2);
      std::printf(" %.2e", std::sqrt(q / (s1 - s0)));
    }
    std::printf("\n");
  }
  o.drive.resize(job->setpoints.size());
  for (std::size_t i = 0; i < o.drive.size(); ++i) o.drive[i] = job->setpoints[i].dp_des_n_s;
  return o;
}

void print(const char* what, const Outcome& o) {
  std::printf("  %-22s true %.3f %%  measured %.3f %%  %s | bands %%:", what, 100 * o.rel_true,
              100 * o.rel_meas, o.completed ? "completed" : "ABORTED");
  for (double b : o.band) std::printf(" %.3f", 100 * b);
  std::printf("\n");
}

// TRS (true and measured acceleration) over RRS (the played reference), 5 %, 1-33 Hz.
void spectra(const Outcome& o, double dt) {
  const auto f = signal::log_frequency_grid(1.0, 33.0, 30);
  // Decimate to 1 kHz (band-limited) first: 33 Hz is far below its Nyquist.
  auto dec = [&](const std::vector<double>& x) { return signal::resample_record(x, dt, 1e-3); };
  const auto rrs = signal::pseudo_accel_spectrum(dec(o.aref), 1e-3, f, 0.05);
  const auto trs = signal::pseudo_accel_spectrum(dec(o.a_meas), 1e-3, f, 0.05);
  double lo = 1e9, hi = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    lo = std::min(lo, trs[i] / rrs[i]);
    hi = std::max(hi, trs[i] / rrs[i]);
  }
  std::printf("  TRS/RRS (measured) over 1-33 Hz: %.4f .. %.4f\n", lo, hi);
}

}  // namespace

int main(int argc, char** argv) {
  std::string which = "both";
  std::vector<double> levels = {-12, -6};
  control::RefinementOptions ro;
  control::TvcGains gains{1.0, 0.5, 0.25};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--record")) which = argv[i + 1];
    if (!std::strcmp(argv[i], "--levels")) {
      levels.clear();
      std::stringstream ss(argv[i + 1]);
      std::string tok;
      while (std::getline(ss, tok, ',')) levels.push_back(std::stod(tok));
    }
    if (!std::strcmp(argv[i], "--relaxation")) ro.relaxation = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--noise-weight")) ro.noise_rms_m_s2 = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--min-coherence")) ro.min_coherence = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--ka")) gains.ka = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--kv")) gains.kv = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--kd")) gains.kd = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--vref")) g_vref = std::stoi(argv[i + 1]) != 0;
    if (!std::strcmp(argv[i], "--lf")) g_lf = std::stoi(argv[i + 1]) != 0;
    if (!std::strcmp(argv[i], "--rest")) g_rest = std::stoi(argv[i + 1]) != 0;
    if (!std::strcmp(argv[i], "--run-noise")) g_run_noise = std::stoi(argv[i + 1]) != 0;
  }
  plant::PlantParams pp;
  io::SimulatedPlant plant(pp);
  const auto known = jobs::KnownPlant::from(pp);
  const double dt = pp.dt_s;

  sysid::IdentificationSettings ids;
  ids.estimator = sysid::Estimator::kHv;
  rt::InterlockLimits lim;
  auto ijob = jobs::build_identification_job(ids, known, lim, 1);
  plant.set_noise({true, 1});
  plant.reset();
  rt::LoopConfig cfg;
  cfg.pacing = rt::Pacing::kFast;
  cfg.lock_memory = false;
  rt::run_blocking(plant, *ijob, cfg);
  const auto ident = sysid::identify_from_record(jobs::identification_record(*ijob, ids), ids, pp);
  ijob.reset();
  if (std::getenv("SEISMIC_IF")) {
    const auto lfm = control::fit_low_frequency(ident.response);
    std::printf("  low-frequency model: M0 %.0f kg, M2 %.1f kg s^2, C %.0f N s/m\n", lfm.mass_kg,
                lfm.mass_w2_kg_s2, lfm.damping_ns_m);
    const auto& r = ident.response;
    for (double f : {0.1, 0.15, 0.2, 0.3, 0.5, 0.7, 1.0, 2.0, 5.0}) {
      const auto k = static_cast<std::size_t>(std::llround(f / r.df_hz()));
      (void)0;
      std::printf("  %.2f Hz: coherence %.3f |inv*frf| %.3f  M_eff %.0f kg\n", r.freq_hz[k],
                  r.coherence[k], std::abs(r.inv[k] * r.frf[k]),
                  1.0 / std::abs(r.frf[k] * std::complex<double>(0, 2 * M_PI * r.freq_hz[k])));
    }
  }

  for (const std::string rec : {"elcentro", "synthetic"}) {
    if (which != "both" && which != rec) continue;
    std::vector<double> raw;
    double rdt = 0.01;
    if (rec == "elcentro") {
      raw = read_at2(std::string(SHAKELAB_SOURCE_DIR) + "/tests/data/elcentro-1940-ns.at2", rdt);
    } else {
      raw = experiments::robustness_reference(2, 20.0, rdt, 1);
      const double p = signal::peak_abs(raw);
      for (double& v : raw) v *= 0.5 * 9.80665 / p;
    }
    signal::ConditioningOptions co;
    const auto ac = signal::choose_highpass(raw, rdt, co, signal::TableEnvelope{});
    co.highpass_hz = ac.corner_hz;
    auto a = signal::resample_record(signal::condition_record(raw, rdt, co), rdt, dt);
    a = signal::rest_to_rest_taper(a, dt, co.taper_s);
    const auto pk = signal::motion_peaks(a, dt);
    std::printf(
        "%s: corner %.3f Hz, %zu samples, rms %.4f m/s^2, peak %.3f m/s^2, d %.4f m, v "
        "%.3f m/s\n",
        rec.c_str(), ac.corner_hz, a.size(), signal::rms(a), signal::peak_abs(a), pk.displacement_m,
        pk.velocity_m_s);
    jobs::RunInputs in;
    in.a_ref_m_s2 = a;
    in.band_lo_hz = 0.5 * ac.corner_hz;
    in.rest_to_rest = g_rest;
    in.low_frequency_model = g_lf;
    in.controller.if_shaping.f2_reference_velocity = g_vref;
    const auto model = g_lf ? control::extend_low_frequency(ident.response) : ident.response;
    in.band_hi_hz = std::min(0.45 / rdt, 0.45 / dt);
    in.controller.kind = control::ControllerKind::kFlTvc;
    in.controller.variant = control::Variant::kImproved;
    in.controller.tvc = gains;
    in.limits = lim;
    const auto loop =
        control::LoopModel::from(ident.hydraulics, known.chamber_volume_m3,
                                 known.supply_pressure_pa, known.return_pressure_pa, gains, dt);
    in.level_scale = 1.0;
    Outcome o = run(plant, in, known, ident, 2);
    print("no pre-run", o);
    {
      jobs::PredictionLimits pl;
      pl.interlocks = lim;
      pl.accel_noise_rms_m_s2 =
          g_run_noise ? pp.sensors.noise_rms_v * pp.sensors.accel_gain_m_s2_v : 0.0;
      const auto pr = jobs::predict_run(a, ident, known, pl, gains);
      std::printf("  predicted tracking error %.3f %% (%.5f m/s^2)\n", 100 * pr.tracking_error_rel,
                  pr.tracking_error_rms_m_s2);
    }
    spectra(o, dt);
    std::vector<double> drive = o.drive;
    std::uint64_t seed = 3;
    for (double L : levels) {
      in.level_scale = std::pow(10.0, L / 20.0);
      in.fl_drive_n_s = drive;
      Outcome p = run(plant, in, known, ident, seed++);
      char name[64];
      std::snprintf(name, sizeof name, "pre-run %+.0f dB", L);
      print(name, p);
      ro.band_hi_hz = in.band_hi_hz;
      control::RefinementReport rep;
      drive = control::refine_drive(p.drive, p.aref, p.a_meas, in.level_scale, dt, model, loop, ro,
                                    &rep);
      std::printf(
          "    refinement: error %.4f m/s^2 (unit level), correction %.1f N/s rms, "
          "mean weight %.2f\n",
          rep.error_rms_m_s2, rep.correction_rms_n_s, rep.mean_weight_in_band);
      in.level_scale = 1.0;
      in.fl_drive_n_s = drive;
      Outcome f = run(plant, in, known, ident, 2);
      print("  -> full level", f);
      spectra(f, dt);
    }
  }
  return 0;
}

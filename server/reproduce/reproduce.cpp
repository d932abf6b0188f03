#include "server/reproduce/reproduce.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "engine/experiments/paper_section4.hpp"

#ifndef SHAKELAB_SOURCE_DIR
#define SHAKELAB_SOURCE_DIR "."
#endif

namespace shakelab::server::reproduce {
namespace fs = std::filesystem;
using experiments::ScenarioOutcome;
using nlohmann::json;

void add_reproduce_options(CLI::App& sub, ReproduceOptions& o) {
  sub.add_option("--out", o.out_dir, "Output directory (results.json, csv/, figures/)");
  sub.add_option("--seeds", o.seeds, "Independent repetitions (reference, excitation, noise)")
      ->check(CLI::Range(1, 100));
  sub.add_option("--seed", o.base_seed, "Seed of the first repetition");
  sub.add_flag("!--no-plots", o.plots, "Do not run scripts/plot_reproduce.py");
  sub.add_flag("!--no-csv", o.csv, "Do not write the figure CSVs");
  sub.add_flag("!--no-robustness", o.robustness,
               "Skip the robustness table (other buildings, sweep, earthquake; issue 8)");
}

namespace {

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// A figure over repetitions: the mean, plus {min, max} when there are several.
void put(json& j, const char* key, const std::vector<double>& v) {
  j[key] = mean(v);
  if (v.size() > 1) {
    j["spread"][key] = {{"min", *std::min_element(v.begin(), v.end())},
                        {"max", *std::max_element(v.begin(), v.end())}};
  }
}

json scenario_json(const ScenarioOutcome& s) {
  json j;
  put(j, "accel_error_rms_m_s2", s.accel_error_rms_m_s2);
  if (s.paper_m_s2 > 0.0) j["paper_m_s2"] = s.paper_m_s2;
  const auto aborted = static_cast<int>(
      std::count(s.status.begin(), s.status.end(), experiments::RunStatus::kAborted));
  j["status"] = aborted > 0 ? "aborted" : "completed";
  std::string reason;
  for (const auto& r : s.abort_reason)
    if (!r.empty()) reason = r;
  j["abort_reason"] = reason.empty() ? json(nullptr) : json(reason);
  put(j, "stop_time_s", s.stop_time_s);
  put(j, "accel_error_rms_measured_m_s2", s.accel_error_rms_measured_m_s2);
  put(j, "peak_displacement_m", s.peak_displacement_m);
  if (s.status.size() > 1) {
    j["aborted_repetitions"] = aborted;
    j["per_seed"] = {{"accel_error_rms_m_s2", s.accel_error_rms_m_s2},
                     {"stop_time_s", s.stop_time_s}};
  }
  return j;
}

json hydraulics_json(const experiments::IdentificationOutcome& id) {
  json j = json::object();
  for (const auto& r : id.hydraulics) {
    json e;
    put(e, "identified", r.identified);
    e["model"] = r.model;
    put(e, "rel_error_pct", r.rel_error_pct);
    if (r.paper_rel_error_pct > 0.0) e["paper_rel_error_pct"] = r.paper_rel_error_pct;
    j[r.name] = e;
  }
  return j;
}

json quality_json(const sysid::IdentificationResult& r) {
  return {{"estimator", r.settings.estimator == sysid::Estimator::kH1   ? "h1"
                        : r.settings.estimator == sysid::Estimator::kH2 ? "h2"
                                                                        : "hv"},
          {"min_coherence_in_band", r.quality.min_coherence_in_band},
          {"mean_coherence_in_band", r.quality.mean_coherence_in_band},
          {"band_hz", {r.quality.band_lo_hz, r.quality.band_hi_hz}},
          {"low_coherence_bins", r.quality.low_coherence_bins}};
}

void write_identification_csv(const fs::path& p, const experiments::IdentificationOutcome& id) {
  std::ofstream f(p);
  f << "f_hz,af_re,af_im,af_model_re,af_model_im,frf_re,frf_im,frf_model_re,frf_model_im,"
       "if_re,if_im,if_model_re,if_model_im,coherence,volt_re,volt_im,volt_model_re,"
       "volt_model_im,volt_coherence\n";
  const auto& r = id.result.response;
  const auto& v = id.result.voltage_response;
  f.precision(9);
  for (std::size_t k = 0; k < r.freq_hz.size(); ++k) {
    const auto ifm = std::abs(id.frf_model[k]) > 0 ? 1.0 / id.frf_model[k] : std::complex<double>{};
    const auto vv = k < v.af.size() ? v.af[k] : std::complex<double>{};
    const double vc = k < v.coherence.size() ? v.coherence[k] : 0.0;
    f << r.freq_hz[k] << ',' << r.af[k].real() << ',' << r.af[k].imag() << ','
      << id.af_model[k].real() << ',' << id.af_model[k].imag() << ',' << r.frf[k].real() << ','
      << r.frf[k].imag() << ',' << id.frf_model[k].real() << ',' << id.frf_model[k].imag() << ','
      << r.inv[k].real() << ',' << r.inv[k].imag() << ',' << ifm.real() << ',' << ifm.imag() << ','
      << r.coherence[k] << ',' << vv.real() << ',' << vv.imag() << ',' << id.voltage_model[k].real()
      << ',' << id.voltage_model[k].imag() << ',' << vc << '\n';
  }
}

// Time histories at 2 kHz (every 5th sample of the 10 kHz run): enough for plots up to
// 100 Hz and a twentieth of the size.
void write_time_csv(const fs::path& p, const experiments::Section4Result& res,
                    const ScenarioOutcome& s, std::size_t decimate) {
  const auto& h = s.history;
  if (h.a_m_s2.empty()) return;
  std::ofstream f(p);
  f << "t_s,a_ref_m_s2,a_m_s2,err_m_s2,x_m,d_ref_m,u_v,spool_m,y_des_m,drive,dp_n_s\n";
  f.precision(9);
  for (std::size_t i = 0; i < h.a_m_s2.size(); i += decimate) {
    const double aref = res.a_ref_m_s2[i];
    f << static_cast<double>(i) * res.dt_s << ',' << aref << ',' << h.a_m_s2[i] << ','
      << aref - h.a_m_s2[i] << ',' << h.x_m[i] << ',' << res.d_ref_m[i] << ',' << h.u_v[i] << ','
      << h.spool_m[i] << ',' << (i < h.y_des_m.size() ? h.y_des_m[i] : 0.0) << ','
      << (i < s.drive.size() ? s.drive[i] : 0.0) << ',' << h.dp_n_s[i] << '\n';
  }
}

}  // namespace

int run_reproduce(const ReproduceOptions& o) {
  if (o.seeds < 1) {
    throw std::invalid_argument("reproduce: --seeds must be >= 1, got " + std::to_string(o.seeds));
  }
  experiments::Section4Options opt;
  opt.seeds = o.seeds;
  opt.base_seed = o.base_seed;
  opt.keep_histories = o.csv;
  opt.robustness = o.robustness;
  if (o.identification_blocks > 0) opt.identification.blocks = o.identification_blocks;
  if (o.block_duration_s > 0) opt.identification.block_duration_s = o.block_duration_s;
  if (o.reference_duration_s > 0) opt.reference.duration_s = o.reference_duration_s;

  if (!o.quiet) {
    std::printf("shakelab reproduce: paper Section 4 on the simulated plant, %d repetition(s)\n",
                o.seeds);
    std::fflush(stdout);
  }
  const experiments::Section4Result res = experiments::run_paper_section4(opt);

  json j;
  j["reference"] = {
      {"peak_displacement_m", res.reference.peak_displacement_m},
      {"peak_velocity_m_s", res.reference.peak_velocity_m_s},
      {"peak_accel_m_s2", res.reference.peak_accel_m_s2},
      {"paper",
       {{"peak_displacement_m", 0.03}, {"peak_velocity_m_s", 0.4}, {"peak_accel_m_s2", 25.0}}}};
  j["scenarios"] = json::object();
  for (const auto& s : res.scenarios) j["scenarios"][s.name] = scenario_json(s);
  j["improved_scenarios"] = json::object();
  for (const auto& s : res.improved_scenarios) j["improved_scenarios"][s.name] = scenario_json(s);
  j["robustness"] = json::object();
  for (const auto& c : res.robustness) {
    j["robustness"][c.name] = {
        {"description", c.description},
        {"reference_peak_accel_m_s2", c.reference_peak_accel_m_s2},
        {"reference_peak_displacement_m", c.reference_peak_displacement_m},
        {"paper", scenario_json(c.paper)},
        {"improved", scenario_json(c.improved)},
        {"improved_recommended_gains", scenario_json(c.improved_recommended)}};
  }
  j["hydraulic_identification"] = {{"noise_free", hydraulics_json(res.noise_free)},
                                   {"noisy", hydraulics_json(res.noisy)}};
  j["identification_quality"] = {{"noise_free", quality_json(res.noise_free.result)},
                                 {"noisy", quality_json(res.noisy.result)}};
  std::vector<double> runs;
  for (const auto& s : res.scenarios)
    if (s.name.rfind("fl_tvc", 0) == 0)
      runs.insert(runs.end(), s.wall_time_s.begin(), s.wall_time_s.end());
  std::vector<double> ident = res.noise_free.wall_time_s;
  ident.insert(ident.end(), res.noisy.wall_time_s.begin(), res.noisy.wall_time_s.end());
  j["timing_s"] = {{"identification", mean(ident)}, {"per_test_run", mean(runs)}};
  j["settings"] = {{"seeds", o.seeds},
                   {"base_seed", o.base_seed},
                   {"variant", "scenarios: paper (circular drive); improved_scenarios: improved"},
                   {"drive_convolution", "paper: circular, improved: linear"},
                   {"recommended_gains",
                    {opt.recommended_gains.kd, opt.recommended_gains.kv, opt.recommended_gains.ka}},
                   {"fade_s", opt.fade_s},
                   {"run_path", "jobs::build_run_job + rt::run_blocking (the service's path)"},
                   {"classical_gain", opt.classical_gain},
                   {"classical_iterations", opt.classical_iterations},
                   {"tvc_gains", {opt.gains.kd, opt.gains.kv, opt.gains.ka}},
                   {"tvc_high_gains", {opt.high_gains.kd, opt.high_gains.kv, opt.high_gains.ka}},
                   {"stroke_limit_m", opt.stroke_limit_m},
                   {"identification_blocks", opt.identification.blocks},
                   {"reference_duration_s", opt.reference.duration_s},
                   {"error_signal", "true table acceleration (simulator output)"}};

  // Acceptance of issue 4 (3x the paper with TVC, classical within 15 %, iteration 5 < 1).
  auto err = [&](const char* n) {
    return j["scenarios"].contains(n) ? j["scenarios"][n]["accel_error_rms_m_s2"].get<double>()
                                      : NAN;
  };
  bool ok = err("fl_tvc") <= 3 * 0.087 && err("fl_tvc_noise") <= 3 * 0.403 &&
            err("fl_tvc_noise_high_gains") <= 3 * 0.1154 &&
            std::abs(err("classical_iter1") / 1.484 - 1.0) <= 0.15 &&
            err("classical_iter5") < 0.8 * err("classical_iter1") &&
            err("fl_tvc") < err("classical_iter1");
  j["acceptance_issue4"] = ok;

  std::error_code ec;
  const fs::path out(o.out_dir);
  fs::create_directories(out, ec);
  {
    std::ofstream f(out / "results.json");
    if (!f) {
      std::fprintf(stderr, "reproduce: cannot write %s\n", (out / "results.json").c_str());
      return 1;
    }
    f << j.dump(2) << '\n';
  }
  if (o.csv) {
    fs::create_directories(out / "csv", ec);
    write_identification_csv(out / "csv" / "identification_noise_free.csv", res.noise_free);
    write_identification_csv(out / "csv" / "identification_noisy.csv", res.noisy);
    for (const auto& s : res.scenarios)
      write_time_csv(out / "csv" / ("time_" + s.name + ".csv"), res, s, 5);
    for (const auto& s : res.improved_scenarios)
      write_time_csv(out / "csv" / ("time_improved_" + s.name + ".csv"), res, s, 5);
  }

  if (!o.quiet) {
    std::printf("\nreference peaks: %.1f mm, %.3f m/s, %.2f m/s^2 (paper ~30 mm, 0.4 m/s, 25)\n",
                1e3 * res.reference.peak_displacement_m, res.reference.peak_velocity_m_s,
                res.reference.peak_accel_m_s2);
    std::printf("\n%-31s %11s %11s %11s  %s\n", "scenario", "paper m/s^2", "ShakeLab", "improved",
                "status (paper-faithful)");
    for (const auto& s : res.scenarios) {
      const json& js = j["scenarios"][s.name];
      const bool has_imp = j["improved_scenarios"].contains(s.name);
      char imp[32] = "-";
      if (has_imp) {
        std::snprintf(imp, sizeof imp, "%.4f",
                      j["improved_scenarios"][s.name]["accel_error_rms_m_s2"].get<double>());
      }
      std::string st = js["status"].get<std::string>();
      if (st == "aborted") {
        char buf[96];
        std::snprintf(
            buf, sizeof buf, " (%s at %.2f s)",
            js["abort_reason"].is_null() ? "?" : js["abort_reason"].get<std::string>().c_str(),
            js["stop_time_s"].get<double>());
        st += buf;
      }
      if (js.contains("spread")) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " [%.4f..%.4f]",
                      js["spread"]["accel_error_rms_m_s2"]["min"].get<double>(),
                      js["spread"]["accel_error_rms_m_s2"]["max"].get<double>());
        st += buf;
      }
      if (has_imp && j["improved_scenarios"][s.name]["status"] == "aborted") {
        char buf[64];
        std::snprintf(buf, sizeof buf, "; improved aborted at %.2f s",
                      j["improved_scenarios"][s.name]["stop_time_s"].get<double>());
        st += buf;
      }
      if (s.paper_m_s2 > 0)
        std::printf("%-31s %11.4f %11.4f %11s  %s\n", s.name.c_str(), s.paper_m_s2,
                    js["accel_error_rms_m_s2"].get<double>(), imp, st.c_str());
      else
        std::printf("%-31s %11s %11.4f %11s  %s\n", s.name.c_str(), "-",
                    js["accel_error_rms_m_s2"].get<double>(), imp, st.c_str());
    }
    for (const auto& s : res.improved_scenarios) {
      if (j["scenarios"].contains(s.name)) continue;
      std::printf("%-31s %11s %11s %11.4f  (improved only: gains %.3g/%.3g/%.3g)\n", s.name.c_str(),
                  "-", "-", j["improved_scenarios"][s.name]["accel_error_rms_m_s2"].get<double>(),
                  opt.recommended_gains.kd, opt.recommended_gains.kv, opt.recommended_gains.ka);
    }
    if (!res.robustness.empty()) {
      std::printf("\nrobustness (noise on, no retuning), RMS error m/s^2\n");
      std::printf("%-20s %10s %10s %10s  %s\n", "case", "paper", "improved", "impr. rec.",
                  "status paper / improved / rec.");
      for (const auto& c : res.robustness) {
        std::printf("%-20s %10.4f %10.4f %10.4f  %s / %s / %s\n", c.name.c_str(),
                    mean(c.paper.accel_error_rms_m_s2), mean(c.improved.accel_error_rms_m_s2),
                    mean(c.improved_recommended.accel_error_rms_m_s2),
                    experiments::to_string(c.paper.status[0]),
                    experiments::to_string(c.improved.status[0]),
                    experiments::to_string(c.improved_recommended.status[0]));
      }
    }
    std::printf("\nTable 2, relative error %%       noise-free (paper)        noisy (paper)\n");
    for (std::size_t i = 0; i < res.noise_free.hydraulics.size(); ++i) {
      const auto& a = res.noise_free.hydraulics[i];
      const auto& b = res.noisy.hydraulics[i];
      std::printf("  %-20s %12.4g (%9.4g)   %12.4g (%9.4g)\n", a.name.c_str(),
                  mean(a.rel_error_pct), a.paper_rel_error_pct, mean(b.rel_error_pct),
                  b.paper_rel_error_pct);
    }
    std::printf("\ntiming: identification %.2f s, per 20 s FL+TVC run %.3f s\n",
                j["timing_s"]["identification"].get<double>(),
                j["timing_s"]["per_test_run"].get<double>());
    std::printf("acceptance (issue 4): %s\nwrote %s\n", ok ? "met" : "NOT met",
                (out / "results.json").c_str());
  }

  std::fflush(stdout);
  if (o.plots && o.csv) {
    const std::string script = o.plot_script.empty()
                                   ? std::string(SHAKELAB_SOURCE_DIR) + "/scripts/plot_reproduce.py"
                                   : o.plot_script;
    if (fs::exists(script) && fs::exists(o.python)) {
      const std::string cmd = "'" + o.python + "' '" + script + "' '" + out.string() + "'";
      const int rc = std::system(cmd.c_str());
      if (rc != 0 && !o.quiet) std::fprintf(stderr, "reproduce: plotting failed (%d)\n", rc);
    } else if (!o.quiet) {
      std::printf("plots skipped: %s or %s missing\n", script.c_str(), o.python.c_str());
    }
  }
  return ok ? 0 : 3;
}

}  // namespace shakelab::server::reproduce

// Accuracy study (issue 19): identification and run through the same engine code the service
// uses (jobs::build_identification_job / build_run_job, rt::run_blocking), noise on, the error
// measured against the simulator's TRUE table acceleration, per band, over seeds. Prints
// figures; it is not a test and ctest does not run it.
//
//   accuracy_study [--case paper|sweep|quake|mass0.5|mass2|stiff0.5|stiff2|damp2|damp10]
//                  [--seeds N] [--estimator h1|hv|auto] [--excitation flat|shaped]
//                  [--ident-noise 0|1] [--run-noise 0|1] [--fade S] [--variant paper|improved]
//                  [--smoothing REL] [--smoothing-from HZ] [--coherence-weighted 0|1]
//                  [--amplitude V] [--corner HZ] [--rest S] [--duty D] [--blocks N]
//                  [--ka|--kv|--kd GAIN] [--advance SAMPLES]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "engine/control/response_shaping.hpp"
#include "engine/experiments/paper_section4.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/plant/linear_model.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/fft.hpp"
#include "engine/signal/reference.hpp"
#include "engine/sysid/identification.hpp"

using namespace shakelab;

namespace {

struct Args {
  std::string case_name = "paper";
  int seeds = 3;
  std::string estimator = "hv";
  std::string excitation = "flat";
  bool ident_noise = true, run_noise = true;
  double fade_s = 0.25;
  std::string variant = "improved";
  double smoothing = 0.03, smoothing_from = 20.0;
  int coherence_weighted = 1, fit_order = 2;
  std::uint64_t ref_seed = 1;  ///< 0: the run's seed
  double corner_hz = 15.9;
  double amplitude_v = 0.02;
  double kd = 1.0, kv = 0.5, ka = 0.25;
  int f2_ref = 1;
  double rest_s = 2.0, duty = 0.5;
  int blocks = 16;
  double advance = 1.0;
};

struct Bands {
  double total = 0;
  double b[5] = {0, 0, 0, 0, 0};
};

Bands band_rms(const std::vector<double>& e, double dt) {
  Bands out;
  const std::size_t n = e.size();
  double s = 0;
  for (double v : e) s += v * v;
  out.total = std::sqrt(s / static_cast<double>(n));
  const std::size_t nfft = signal::next_fast_size(n);
  std::vector<double> x(nfft, 0.0);
  std::copy(e.begin(), e.end(), x.begin());
  signal::RealFft fft(nfft);
  std::vector<std::complex<double>> X(fft.bins());
  fft.forward(x.data(), X.data());
  const double df = 1.0 / (static_cast<double>(nfft) * dt);
  const double edges[5][2] = {{0, 1}, {1, 10}, {10, 40}, {40, 80}, {80, 5000}};
  for (int bi = 0; bi < 5; ++bi) {
    double p = 0;
    for (std::size_t k = 0; k < X.size(); ++k) {
      const double f = static_cast<double>(k) * df;
      if (f < edges[bi][0] || f >= edges[bi][1]) continue;
      p += (k == 0 ? 1.0 : 2.0) * std::norm(X[k]);
    }
    out.b[bi] = std::sqrt(p / static_cast<double>(nfft) / static_cast<double>(n));
  }
  return out;
}

plant::PlantParams case_plant(const std::string& c) {
  plant::PlantParams p;
  if (c == "mass0.5") p.structure.storey_mass_kg *= 0.5;
  if (c == "mass2") p.structure.storey_mass_kg *= 2.0;
  if (c == "stiff0.5") p.structure.storey_stiffness_n_m *= 0.5;
  if (c == "stiff2") p.structure.storey_stiffness_n_m *= 2.0;
  if (c == "damp2") p.structure.modal_damping_ratio = 0.02;
  if (c == "damp10") p.structure.modal_damping_ratio = 0.10;
  return p;
}

struct Reference {
  std::vector<double> a;
  double lo = 0.5, hi = 100.0;
};

Reference case_reference(const std::string& c, double dt, std::uint64_t seed) {
  Reference r;
  if (c == "sweep") {
    r.a = experiments::robustness_reference(1, 20.0, dt, seed);
    r.lo = 0.1;  // a record: the service integrates from 0.1 Hz
    r.hi = std::min(0.45 / dt, 0.5 / dt);
    return r;
  }
  if (c == "quake") {
    r.a = experiments::robustness_reference(2, 20.0, dt, seed);
    r.lo = 0.1;
    r.hi = 0.45 / dt;
    return r;
  }
  signal::RandomReferenceSpec s;
  s.dt_s = dt;
  s.seed = seed;
  r.a = signal::random_reference(s);
  r.lo = 0.5;
  r.hi = 100.0;
  return r;
}

double parse_d(const char* s) { return std::strtod(s, nullptr); }

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--case")
      a.case_name = v;
    else if (k == "--seeds")
      a.seeds = std::atoi(v);
    else if (k == "--estimator")
      a.estimator = v;
    else if (k == "--excitation")
      a.excitation = v;
    else if (k == "--ident-noise")
      a.ident_noise = std::atoi(v) != 0;
    else if (k == "--run-noise")
      a.run_noise = std::atoi(v) != 0;
    else if (k == "--fade")
      a.fade_s = parse_d(v);
    else if (k == "--variant")
      a.variant = v;
    else if (k == "--smoothing")
      a.smoothing = parse_d(v);
    else if (k == "--smoothing-from")
      a.smoothing_from = parse_d(v);
    else if (k == "--coherence-weighted")
      a.coherence_weighted = std::atoi(v);
    else if (k == "--fit-order")
      a.fit_order = std::atoi(v);
    else if (k == "--corner")
      a.corner_hz = parse_d(v);
    else if (k == "--ref-seed")
      a.ref_seed = std::strtoull(v, nullptr, 10);
    else if (k == "--amplitude")
      a.amplitude_v = parse_d(v);
    else if (k == "--ka")
      a.ka = parse_d(v);
    else if (k == "--kv")
      a.kv = parse_d(v);
    else if (k == "--kd")
      a.kd = parse_d(v);
    else if (k == "--f2-ref")
      a.f2_ref = std::atoi(v);
    else if (k == "--rest")
      a.rest_s = parse_d(v);
    else if (k == "--duty")
      a.duty = parse_d(v);
    else if (k == "--blocks")
      a.blocks = std::atoi(v);
    else if (k == "--advance")
      a.advance = parse_d(v);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const plant::PlantParams pp = case_plant(a.case_name);
  const double dt = pp.dt_s;
  const jobs::KnownPlant known = jobs::KnownPlant::from(pp);
  rt::LoopConfig cfg;
  cfg.pacing = rt::Pacing::kFast;
  cfg.lock_memory = false;
  rt::InterlockLimits limits;
  io::SimulatedPlant plant(pp);
  const auto f_model = [&](const sysid::FrequencyResponse& r) {
    return plant::force_rate_frf(pp, r.freq_hz);
  };

  std::printf("case %s estimator %s excitation %s ident_noise %d run_noise %d fade %.3g\n",
              a.case_name.c_str(), a.estimator.c_str(), a.excitation.c_str(), a.ident_noise,
              a.run_noise, a.fade_s);
  std::printf("%4s %9s %9s | %8s %8s %8s %8s %8s | IF rms err %% 10-40 40-60 60-80\n", "seed",
              "true", "meas", "0-1", "1-10", "10-40", "40-80", "80+");
  double sum_true = 0;
  for (int rep = 0; rep < a.seeds; ++rep) {
    const std::uint64_t seed = 1 + static_cast<std::uint64_t>(rep);
    sysid::IdentificationSettings ids;
    ids.seed = seed;
    ids.estimator = a.estimator == "h1"   ? sysid::Estimator::kH1
                    : a.estimator == "hv" ? sysid::Estimator::kHv
                                          : sysid::Estimator::kAuto;
    ids.excitation =
        a.excitation == "flat" ? sysid::ExcitationKind::kFlat : sysid::ExcitationKind::kShaped;
    ids.shaped_corner_hz = a.corner_hz;
    ids.amplitude_v = a.amplitude_v;
    ids.rest_duration_s = a.rest_s;
    ids.duty_cycle = a.duty;
    ids.blocks = a.blocks;
    auto ijob = jobs::build_identification_job(ids, known, limits, 1);
    plant.set_noise({a.ident_noise, seed * 7919 + 1});
    plant.reset();
    if (rt::run_blocking(plant, *ijob, cfg) != rt::JobStatus::kCompleted) {
      std::printf("identification stopped\n");
      return 1;
    }
    {
      double px = 0, pa = 0, pu = 0, pf = 0;
      const auto& r = ijob->recording;
      for (std::size_t i = 0; i < r.samples; ++i) {
        px = std::max(px, std::abs(r.x[i]));
        pa = std::max(pa, std::abs(r.a[i]));
        pu = std::max(pu, std::abs(r.u[i]));
        pf = std::max(pf, std::abs(r.p1[i] - r.p2[i]) * 5.9e-3);
      }
      std::printf("ident peaks: x %.4g m, a %.4g m/s2, u %.4g V, F %.4g N\n", px, pa, pu, pf);
    }
    const auto ident =
        sysid::identify_from_record(jobs::identification_record(*ijob, ids), ids, pp);
    ijob.reset();
    {
      const auto& q = ident.quality;
      std::printf("  %s | kappa %.3g | peak u %.4g V rms %.4g V | noise a %.4g F %.4g\n",
                  q.estimator_reason.c_str(), q.hv_kappa, q.excitation_peak_v, q.excitation_rms_v,
                  q.noise_floor.accel_rms_m_s2, q.noise_floor.force_rms_n);
      const auto& h = ident.hydraulics;
      const auto& t = pp.hydraulic;
      std::printf(
          "    hydraulics rel err %%: Aw %.3g beta %.3g g %.3g Cp %.3g mp %.3g Csp %.3g tau %.3g\n",
          100 * (h.area_m2 / t.area_m2 - 1), 100 * (h.bulk_modulus_pa / t.bulk_modulus_pa - 1),
          100 * (h.flow_gain / t.flow_gain() - 1),
          100 * (h.rod_damping_ns_m / t.rod_damping_ns_m - 1),
          100 * (h.rod_mass_kg / t.rod_mass_kg - 1),
          100 * (h.spool_gain_m_v / t.spool_gain_m_v - 1),
          100 * (h.spool_time_constant_s / t.spool_time_constant_s - 1));
      for (const auto& b : q.bands)
        std::printf(
            "    %6.3g-%-6.3g Hz: F snr %6.1f dB, a snr %6.1f dB, h1 bias %.4f, coh %.4f, u %.3g "
            "V\n",
            b.lo_hz, b.hi_hz, b.force_snr_db, b.accel_snr_db, b.h1_bias, b.mean_coherence,
            b.excitation_rms_v);
    }
    // IF error against the analytical one, by band.
    const auto frf = f_model(ident.response);
    double ife[4] = {0, 0, 0, 0};
    int cnt[4] = {0, 0, 0, 0};
    for (std::size_t k = 1; k < frf.size(); ++k) {
      const double f = ident.response.freq_hz[k];
      const int b = f >= 10 && f < 40   ? 0
                    : f >= 40 && f < 60 ? 1
                    : f >= 60 && f < 80 ? 2
                    : f >= 1 && f < 10  ? 3
                                        : -1;
      if (b < 0) continue;
      ife[b] += std::norm(ident.response.inv[k] * frf[k] - 1.0);
      ++cnt[b];
    }

    const Reference ref = case_reference(a.case_name, dt, a.ref_seed ? a.ref_seed : seed);
    jobs::RunInputs in;
    in.a_ref_m_s2 = ref.a;
    in.band_lo_hz = ref.lo;
    in.band_hi_hz = ref.hi;
    in.controller.variant =
        a.variant == "paper" ? control::Variant::kPaper : control::Variant::kImproved;
    in.fade_in_s = in.fade_out_s = a.fade_s;
    in.controller.tvc = {a.kd, a.kv, a.ka};
    in.controller.if_shaping.smoothing_rel_halfwidth = a.smoothing;
    in.controller.if_shaping.smoothing_from_hz = a.smoothing_from;
    in.controller.if_shaping.coherence_weighted = a.coherence_weighted != 0;
    in.controller.if_shaping.fit_order = a.fit_order;
    in.controller.if_shaping.advance_samples = a.advance;
    in.controller.if_shaping.f2_reference_velocity = a.f2_ref != 0;
    in.limits = limits;
    auto job = jobs::build_run_job(in, known, &ident, 2);
    plant.set_noise({a.run_noise, seed * 104729 + 3});
    plant.reset();
    const auto st = rt::run_blocking(plant, *job, cfg);
    const std::size_t n = job->samples_executed;
    std::vector<double> e(n), em(n);
    for (std::size_t i = 0; i < n; ++i) {
      e[i] = job->recording.aref[i] - job->recording.a_true[i];  // the loop records the truth
      em[i] = job->recording.err[i];
    }
    const Bands bt = band_rms(e, dt), bm = band_rms(em, dt);
    sum_true += bt.total;
    std::printf(
        "%4llu %9.5f %9.5f | %8.5f %8.5f %8.5f %8.5f %8.5f | %5.2f %5.2f %5.2f (1-10: %5.2f) %s\n",
        static_cast<unsigned long long>(seed), bt.total, bm.total, bt.b[0], bt.b[1], bt.b[2],
        bt.b[3], bt.b[4], 100 * std::sqrt(ife[0] / cnt[0]), 100 * std::sqrt(ife[1] / cnt[1]),
        100 * std::sqrt(ife[2] / cnt[2]), 100 * std::sqrt(ife[3] / cnt[3]),
        st == rt::JobStatus::kCompleted ? "" : "ABORTED");
  }
  std::printf("mean true %.5f\n", sum_true / a.seeds);
  return 0;
}

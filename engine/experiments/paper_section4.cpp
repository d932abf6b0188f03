#include "engine/experiments/paper_section4.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/executor.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/plan.hpp"
#include "engine/jobs/plant_setup.hpp"
#include "engine/jobs/reference.hpp"
#include "engine/plant/linear_model.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/integration.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::experiments {

const char* to_string(RunStatus s) noexcept {
  return s == RunStatus::kCompleted ? "completed" : "aborted";
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Paper figures (Sections 4.1, 4.2) and Table 2 relative errors (%), minus signs restored.
struct PaperRow {
  const char* name;
  double noise_free_pct, noisy_pct;
};
constexpr PaperRow kTable2[] = {
    {"Aw", 1.5458e-6, 2.0e-3},   {"beta", 4.3e-2, 4.901e-1}, {"Cd_Ksv_sqrt_2_rho", 9.2e-2, 7.97e-1},
    {"Cp", 1.2e-3, 3.683e-1},    {"mp", 0.0, 0.0},           {"C_sp", 2.009e-1, 4.1317},
    {"tau_sp", 2.017e-1, 4.608},
};

// The simulated plant behind io::Plant, recording the simulator's truth once per cycle (in
// write(), which the cycle calls exactly once, between read() and advance()): the paper's
// figures are against the true table acceleration, which no controller may see. The
// controller itself only gets read(), i.e. the (noisy) sensors.
class TruthRecorder final : public io::Plant {
 public:
  TruthRecorder(io::SimulatedPlant& p, std::size_t cycles, bool keep) : p_(p), keep_(keep) {
    a_.reserve(cycles);
    x_.reserve(cycles);
    if (keep) {
      spool_.reserve(cycles);
      force_.reserve(cycles + 1);
    }
  }
  void reset() override { p_.reset(); }
  [[nodiscard]] io::Measurements read() const noexcept override { return p_.read(); }
  void write(double valve_v) noexcept override {
    const auto& s = p_.true_state();
    if (a_.size() < a_.capacity()) {
      a_.push_back(p_.true_table_accel_m_s2());
      x_.push_back(s.table_x_m());
      if (keep_) {
        spool_.push_back(s.spool_m);
        force_.push_back(p_.params().hydraulic.area_m2 * (s.p1_pa - s.p2_pa));
      }
    }
    p_.write(valve_v);
  }
  void advance() noexcept override { p_.advance(); }
  [[nodiscard]] double dt_s() const noexcept override { return p_.dt_s(); }
  [[nodiscard]] io::PlantKind kind() const noexcept override { return p_.kind(); }

  std::vector<double> a_, x_, spool_, force_;

 private:
  io::SimulatedPlant& p_;
  bool keep_;
};

struct RunOut {
  double rms = 0.0, rms_meas = 0.0;
  RunStatus status = RunStatus::kCompleted;
  std::string reason;
  double stop_t = 0.0, peak_x = 0.0;
  RunHistory hist;
};

rt::LoopConfig blocking_config() {
  rt::LoopConfig cfg;
  cfg.pacing = rt::Pacing::kFast;
  cfg.lock_memory = false;
  return cfg;
}

// One job through the real-time loop's cycle code (rt::run_blocking): the same interlocks,
// fades and abort path as the service. The job's on_start puts the plant at rest.
RunOut run_job(io::SimulatedPlant& plant, rt::Job& job, bool keep) {
  const double dt = plant.dt_s();
  TruthRecorder rec(plant, job.max_cycles(dt), keep);
  const rt::JobStatus st = rt::run_blocking(rec, job, blocking_config());
  RunOut out;
  const std::size_t n = std::min(job.samples_executed, rec.a_.size());
  const auto& r = job.recording;
  double e2 = 0.0, em2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = r.aref[i] - rec.a_[i];
    e2 += e * e;
    em2 += r.err[i] * r.err[i];
  }
  for (double x : rec.x_) out.peak_x = std::max(out.peak_x, std::abs(x));  // settle included
  const double nd = static_cast<double>(std::max<std::size_t>(n, 1));
  out.rms = std::sqrt(e2 / nd);
  out.rms_meas = std::sqrt(em2 / nd);
  out.stop_t = static_cast<double>(n) * dt;
  if (st != rt::JobStatus::kCompleted) {
    out.status = RunStatus::kAborted;
    out.reason = job.abort.trip.reason == rt::TripReason::kStroke
                     ? "stroke_limit"
                     : std::string(rt::to_string(job.abort.trip.reason));
  }
  if (keep) {
    out.hist.a_m_s2.assign(rec.a_.begin(), rec.a_.begin() + static_cast<std::ptrdiff_t>(n));
    out.hist.x_m.assign(rec.x_.begin(), rec.x_.begin() + static_cast<std::ptrdiff_t>(n));
    out.hist.spool_m.assign(rec.spool_.begin(),
                            rec.spool_.begin() + static_cast<std::ptrdiff_t>(n));
    out.hist.u_v.assign(r.u.begin(), r.u.begin() + static_cast<std::ptrdiff_t>(n));
    out.hist.dp_n_s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double f1 = i + 1 < rec.force_.size() ? rec.force_[i + 1] : rec.force_[i];
      out.hist.dp_n_s[i] = (f1 - rec.force_[i]) / dt;
    }
  }
  return out;
}

// The plan's executor for the reproduction: each pass on the simulator through the truth
// recorder, keeping the figures of the last pass and its wall time.
class TruthExecutor final : public jobs::Executor {
 public:
  explicit TruthExecutor(io::SimulatedPlant& plant) : plant_(plant) {}
  std::unique_ptr<rt::Job> execute(std::unique_ptr<rt::Job> job) override {
    const auto t0 = Clock::now();
    last = run_job(plant_, *job, keep);
    wall_s = seconds_since(t0);
    return job;
  }
  bool keep = false;  ///< keep the next pass's histories
  RunOut last;
  double wall_s = 0.0;

 private:
  io::SimulatedPlant& plant_;
};

// Every pass starts from rest with the scenario's noise (as the service's jobs do).
jobs::PassHooks start_with(io::SimulatedPlant& plant, io::NoiseSettings noise) {
  jobs::PassHooks h;
  h.prepare = [&plant, noise](rt::Job& job, int, int) {
    job.on_start = jobs::start_from_rest(&plant, noise);
  };
  return h;
}

void record(ScenarioOutcome& sc, RunOut&& r, double wall, bool first) {
  sc.accel_error_rms_m_s2.push_back(r.rms);
  sc.accel_error_rms_measured_m_s2.push_back(r.rms_meas);
  sc.status.push_back(r.status);
  sc.abort_reason.push_back(r.reason);
  sc.stop_time_s.push_back(r.stop_t);
  sc.peak_displacement_m.push_back(r.peak_x);
  sc.wall_time_s.push_back(wall);
  if (first) sc.history = std::move(r.hist);
}

void add_hydraulic_rows(IdentificationOutcome& out, const sysid::HydraulicEstimate& e,
                        const plant::PlantParams& pp, bool noisy) {
  const auto& h = pp.hydraulic;
  // Table 2 gives Cd Ksv sqrt(2/rho) per unit of normalised spool stroke: g times the full
  // stroke C_sp * 10 V = 1.8 mm (model.md). The stroke is a constant of the valve, so the
  // relative error is that of g.
  const double stroke_m = h.spool_gain_m_v * h.valve_input_limit_v;
  const double identified[] = {
      e.area_m2,     e.bulk_modulus_pa, e.flow_gain * stroke_m, e.rod_damping_ns_m,
      e.rod_mass_kg, e.spool_gain_m_v,  e.spool_time_constant_s};
  const double model[] = {
      h.area_m2,     h.bulk_modulus_pa, h.flow_gain() * stroke_m, h.rod_damping_ns_m,
      h.rod_mass_kg, h.spool_gain_m_v,  h.spool_time_constant_s};
  if (out.hydraulics.empty()) {
    for (const auto& row : kTable2) {
      HydraulicRow r;
      r.name = row.name;
      r.paper_rel_error_pct = noisy ? row.noisy_pct : row.noise_free_pct;
      out.hydraulics.push_back(r);
    }
  }
  for (std::size_t i = 0; i < out.hydraulics.size(); ++i) {
    auto& r = out.hydraulics[i];
    r.model = model[i];
    r.identified.push_back(identified[i]);
    r.rel_error_pct.push_back(100.0 * std::abs(identified[i] - model[i]) / std::abs(model[i]));
  }
}

bool wanted(const Section4Options& o, const std::string& name) {
  return o.only.empty() || std::find(o.only.begin(), o.only.end(), name) != o.only.end();
}

rt::InterlockLimits limits_of(const Section4Options& o) {
  rt::InterlockLimits l;
  l.stroke_limit_m = o.stroke_limit_m;
  return l;
}

// Identification (3.2) as the service runs it: the excitation job through the loop's cycle
// code, then the post-processing of its record.
sysid::IdentificationResult identify_via_job(io::SimulatedPlant& plant,
                                             const sysid::IdentificationSettings& ids,
                                             const plant::PlantParams& known_params,
                                             const rt::InterlockLimits& limits,
                                             io::NoiseSettings noise,
                                             const sysid::HydraulicLsOptions& ls) {
  jobs::BlockingExecutor executor(plant, blocking_config());
  return jobs::execute_identification({ids, limits, ls, 1}, known_params, executor,
                                      start_with(plant, noise));
}

// The references and plants of the robustness table.
struct CaseSpec {
  const char* name;
  const char* description;
  double mass_scale = 1.0, stiffness_scale = 1.0, damping = 0.05;
  int reference = 0;  // 0 random (Section 4), 1 sine sweep, 2 earthquake-like
};

// Band of the drift-free integration of a case's reference: the engine's policy over the
// reference's content (jobs::integration_band). The synthetic record (content 0.4-20 Hz) is
// integrated from 0.2 Hz, an octave below its content as the policy says, up to the Section 4
// band's 100 Hz rather than the policy's 25 Hz: above 25 Hz it has no content, and keeping the
// band keeps the published figure.
jobs::IntegrationBand case_band(const CaseSpec& cs, const Section4Options& o, double dt) {
  switch (cs.reference) {
    case 0:
      return jobs::integration_band(o.reference.band_lo_hz, o.reference.band_hi_hz, dt);
    case 1:
      return jobs::integration_band(1.0, 80.0, dt);  // the sweep's 1-80 Hz
    default:
      return {0.2,
              jobs::integration_band(o.reference.band_lo_hz, o.reference.band_hi_hz, dt).hi_hz};
  }
}
constexpr CaseSpec kCases[] = {
    {"storey_mass_x0.5", "storey mass x0.5, Section 4 reference", 0.5, 1.0, 0.05, 0},
    {"storey_mass_x2", "storey mass x2, Section 4 reference", 2.0, 1.0, 0.05, 0},
    {"stiffness_x0.5", "storey stiffness x0.5, Section 4 reference", 1.0, 0.5, 0.05, 0},
    {"stiffness_x2", "storey stiffness x2, Section 4 reference", 1.0, 2.0, 0.05, 0},
    {"damping_2pct", "modal damping 2 %, Section 4 reference", 1.0, 1.0, 0.02, 0},
    {"damping_10pct", "modal damping 10 %, Section 4 reference", 1.0, 1.0, 0.10, 0},
    {"sine_sweep_1_80hz",
     "log sine sweep 1-80 Hz, 20 s, 10 m/s^2 above 3 Hz (constant 28 mm displacement below)", 1.0,
     1.0, 0.05, 1},
    {"earthquake_0.5g",
     "synthetic earthquake: 0.4-20 Hz filtered noise, 2 s rise / 6 s strong / decay, 0.5 g peak",
     1.0, 1.0, 0.05, 2},
};

}  // namespace

std::vector<double> robustness_reference(int kind, double duration_s, double dt_s,
                                         std::uint64_t seed) {
  const auto n = static_cast<std::size_t>(std::llround(duration_s / dt_s));
  if (kind != 1 && kind != 2) {
    throw std::invalid_argument(
        "robustness_reference: kind must be 1 (sweep) or 2 (earthquake), got " +
        std::to_string(kind));
  }
  std::vector<double> a;
  if (kind == 1) {
    a = signal::sine_sweep(1.0, 80.0, duration_s, 1.0, dt_s, signal::SweepKind::kLogarithmic, 0.5);
    a.resize(n, 0.0);
    // Acceleration 10 m/s^2 where the stroke allows it; below 3 Hz the amplitude falls as f^2
    // so the displacement stays at 28 mm.
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) * dt_s;
      const double f = std::pow(80.0, t / duration_s);
      a[i] *= 10.0 * std::min(1.0, (f / 3.0) * (f / 3.0));
    }
    return a;
  }
  a = signal::band_limited_random(n, dt_s, 0.4, 20.0, seed);
  double peak = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    const double env = t < 2.0   ? 0.5 * (1.0 - std::cos(std::numbers::pi * t / 2.0))
                       : t < 8.0 ? 1.0
                                 : std::exp(-(t - 8.0) / 2.5);
    const double tail = t > duration_s - 1.0
                            ? 0.5 * (1.0 + std::cos(std::numbers::pi * (t - duration_s + 1.0)))
                            : 1.0;
    a[i] *= env * tail;
    peak = std::max(peak, std::abs(a[i]));
  }
  for (double& v : a) v *= 0.5 * 9.81 / peak;
  return a;
}

Section4Result run_paper_section4(const Section4Options& opt) {
  if (opt.seeds < 1 || opt.classical_iterations < 1 || !(opt.stroke_limit_m > 0.0) ||
      !(opt.stroke_limit_m < opt.plant.hydraulic.end_stop_m()) || !(opt.fade_s >= 0.0)) {
    std::ostringstream os;
    os << "paper_section4: seeds=" << opt.seeds
       << " (>= 1), classical_iterations=" << opt.classical_iterations
       << " (>= 1), stroke_limit_m=" << opt.stroke_limit_m << " (in (0, "
       << opt.plant.hydraulic.end_stop_m() << ")), fade_s=" << opt.fade_s << " (>= 0)";
    throw std::invalid_argument(os.str());
  }
  Section4Result res;
  res.options = opt;
  res.dt_s = opt.plant.dt_s;
  const double dt = opt.plant.dt_s;
  const jobs::KnownPlant known = jobs::KnownPlant::from(opt.plant);
  const rt::InterlockLimits limits = limits_of(opt);
  const jobs::IntegrationBand band =
      jobs::integration_band(opt.reference.band_lo_hz, opt.reference.band_hi_hz, dt);

  const char* names[] = {"fl_no_tvc",
                         "fl_tvc",
                         "fl_tvc_noise",
                         "fl_tvc_noise_high_gains",
                         "classical_iter1",
                         "classical_iter5",
                         "fl_tvc_noise_recommended_gains"};
  const double paper[] = {0.55, 0.087, 0.403, 0.1154, 1.484, 0.0, 0.0};
  for (int i = 0; i < 7; ++i) {
    if (!wanted(opt, names[i])) continue;
    ScenarioOutcome sc;
    sc.name = names[i];
    sc.paper_m_s2 = paper[i];
    if (i < 6) res.scenarios.push_back(sc);
    if (opt.improved) res.improved_scenarios.push_back(sc);
  }
  auto scenario = [](std::vector<ScenarioOutcome>& v, const char* name) -> ScenarioOutcome* {
    for (auto& s : v)
      if (s.name == name) return &s;
    return nullptr;
  };

  io::SimulatedPlant plant(opt.plant);
  std::uint64_t job_id = 1;
  for (int rep = 0; rep < opt.seeds; ++rep) {
    const std::uint64_t seed = opt.base_seed + static_cast<std::uint64_t>(rep);
    const bool first = rep == 0;
    const bool keep = first && opt.keep_histories;

    // --- Identification (3.2): noise-free with H1, noisy with Hv.
    sysid::IdentificationSettings ids = opt.identification;
    ids.seed = seed;
    ids.estimator = sysid::Estimator::kH1;
    auto t0 = Clock::now();
    sysid::IdentificationResult id_clean =
        identify_via_job(plant, ids, opt.plant, limits, {false, seed}, {});
    res.noise_free.wall_time_s.push_back(seconds_since(t0));
    add_hydraulic_rows(res.noise_free, id_clean.hydraulics, opt.plant, false);

    ids.estimator = sysid::Estimator::kHv;
    sysid::HydraulicLsOptions ls;
    ls.lowpass_hz = 50.0;  // zero-phase low-pass of the regressors when noisy (model.md)
    t0 = Clock::now();
    sysid::IdentificationResult id_noisy =
        identify_via_job(plant, ids, opt.plant, limits, {true, seed * 7919 + 1}, ls);
    res.noisy.wall_time_s.push_back(seconds_since(t0));
    add_hydraulic_rows(res.noisy, id_noisy.hydraulics, opt.plant, true);

    // --- Reference (4.1).
    signal::RandomReferenceSpec rs = opt.reference;
    rs.dt_s = dt;
    rs.seed = seed;
    const std::vector<double> a_ref = signal::random_reference(rs);

    auto inputs = [&](control::ControllerKind kind, control::Variant v, control::TvcGains g) {
      jobs::RunInputs in;
      in.a_ref_m_s2 = a_ref;
      in.band_lo_hz = band.lo_hz;
      in.band_hi_hz = band.hi_hz;
      in.controller.kind = kind;
      in.controller.variant = v;
      in.controller.tvc = g;
      in.controller.velocity_crossover_hz = opt.velocity_crossover_hz;
      in.controller.classical_gain = opt.classical_gain;
      in.fade_in_s = opt.fade_s;
      in.fade_out_s = opt.fade_s;
      in.limits = limits;
      return in;
    };

    for (const control::Variant variant : {control::Variant::kPaper, control::Variant::kImproved}) {
      const bool imp = variant == control::Variant::kImproved;
      if (imp && !opt.improved) continue;
      auto& scs = imp ? res.improved_scenarios : res.scenarios;
      auto run_fl = [&](const char* name, const sysid::IdentificationResult& id, bool noise,
                        bool tvc, control::TvcGains gains, std::uint64_t noise_seed) {
        ScenarioOutcome* sc = scenario(scs, name);
        if (!sc) return;
        const auto in = inputs(tvc ? control::ControllerKind::kFlTvc : control::ControllerKind::kFl,
                               variant, gains);
        TruthExecutor ex(plant);
        ex.keep = keep;
        const auto run = jobs::execute_run(jobs::plan_run(in, job_id++), known, &id, ex,
                                           start_with(plant, {noise, noise_seed}));
        const rt::Job& job = *run.last;
        if (keep) {
          ex.last.hist.y_des_m.clear();  // Eq 19's demand is internal to the controller
          sc->drive.resize(job.setpoints.size());
          for (std::size_t i = 0; i < job.setpoints.size(); ++i)
            sc->drive[i] = job.setpoints[i].dp_des_n_s;
        }
        record(*sc, std::move(ex.last), ex.wall_s, keep);
      };
      const std::uint64_t ns = seed * 104729;
      run_fl("fl_no_tvc", id_clean, false, false, opt.gains, ns + 1);
      run_fl("fl_tvc", id_clean, false, true, opt.gains, ns + 2);
      run_fl("fl_tvc_noise", id_noisy, true, true, opt.gains, ns + 3);
      run_fl("fl_tvc_noise_high_gains", id_noisy, true, true, opt.high_gains, ns + 4);
      if (imp) {
        run_fl("fl_tvc_noise_recommended_gains", id_noisy, true, true, opt.recommended_gains,
               ns + 4);
      }

      // --- Classical method (4.2), noise-free, voltage IF from the noise-free H1.
      ScenarioOutcome* c1 = scenario(scs, "classical_iter1");
      ScenarioOutcome* c5 = scenario(scs, "classical_iter5");
      if (c1 || c5) {
        // The service's classical plan (jobs::execute_run): each pass's drive follows from the
        // one before by jobs::next_classical_drive.
        auto in = inputs(control::ControllerKind::kClassical, variant, opt.gains);
        in.controller.classical_iterations = c5 ? opt.classical_iterations : 1;
        const auto plan = jobs::plan_run(in, job_id);
        job_id += static_cast<std::uint64_t>(plan.passes);
        TruthExecutor ex(plant);
        jobs::PassHooks hooks = start_with(plant, {false, ns + 5});
        const auto set_up = hooks.prepare;
        hooks.prepare = [&](rt::Job& job, int pass, int passes) {
          set_up(job, pass, passes);
          ex.keep = keep && (pass == 0 || pass + 1 == passes);
        };
        hooks.finished = [&](const rt::Job& job, int pass) {
          std::vector<double> drive;
          if (keep) {
            drive.resize(job.setpoints.size());
            for (std::size_t i = 0; i < drive.size(); ++i) drive[i] = job.setpoints[i].u_ff_v;
          }
          if (pass == 0 && c1) {
            record(*c1, RunOut(ex.last), ex.wall_s, keep);
            if (keep) c1->drive = drive;
          }
          if (pass + 1 == plan.passes && c5) {
            record(*c5, std::move(ex.last), ex.wall_s, keep);
            if (keep) c5->drive = std::move(drive);
          }
        };
        (void)jobs::execute_run(plan, known, &id_clean, ex, hooks);
      }
    }

    // --- Robustness (issue 8): other buildings and references, noise on, no retuning.
    if (opt.robustness) {
      int ci = 0;
      for (const CaseSpec& cs : kCases) {
        ++ci;
        if (first) {
          RobustnessCase rc;
          rc.name = cs.name;
          rc.description = cs.description;
          res.robustness.push_back(rc);
        }
        RobustnessCase& rc = res.robustness[static_cast<std::size_t>(ci - 1)];
        plant::PlantParams pp = opt.plant;
        pp.structure.storey_mass_kg *= cs.mass_scale;
        pp.structure.storey_stiffness_n_m *= cs.stiffness_scale;
        pp.structure.modal_damping_ratio = cs.damping;
        const bool same_plant = cs.mass_scale == 1.0 && cs.stiffness_scale == 1.0 &&
                                cs.damping == opt.plant.structure.modal_damping_ratio;
        io::SimulatedPlant case_plant(pp);
        const std::uint64_t cseed = seed * 1000003 + static_cast<std::uint64_t>(ci);
        sysid::IdentificationSettings cids = opt.identification;
        cids.seed = cseed;
        cids.estimator = sysid::Estimator::kHv;
        const sysid::IdentificationResult id =
            same_plant ? id_noisy
                       : identify_via_job(case_plant, cids, pp, limits, {true, cseed + 17}, ls);
        std::vector<double> a =
            cs.reference == 0
                ? a_ref
                : robustness_reference(cs.reference, opt.reference.duration_s, dt, cseed);
        const jobs::IntegrationBand cband = case_band(cs, opt, dt);
        const auto stats = signal::reference_stats(a, dt, cband.lo_hz, cband.hi_hz);
        rc.reference_peak_accel_m_s2 = stats.peak_accel_m_s2;
        rc.reference_peak_displacement_m = stats.peak_displacement_m;
        auto run_case = [&](ScenarioOutcome& sc, control::Variant v, control::TvcGains g) {
          auto in = inputs(control::ControllerKind::kFlTvc, v, g);
          in.a_ref_m_s2 = a;
          in.band_lo_hz = cband.lo_hz;
          in.band_hi_hz = cband.hi_hz;
          TruthExecutor ex(case_plant);
          (void)jobs::execute_run(jobs::plan_run(in, job_id++), known, &id, ex,
                                  start_with(case_plant, {true, cseed + 29}));
          record(sc, std::move(ex.last), ex.wall_s, false);
        };
        run_case(rc.paper, control::Variant::kPaper, opt.gains);
        run_case(rc.improved, control::Variant::kImproved, opt.gains);
        run_case(rc.improved_recommended, control::Variant::kImproved, opt.recommended_gains);
      }
    }

    if (first) {
      res.reference = signal::reference_stats(a_ref, dt, band.lo_hz, band.hi_hz);
      res.noise_free.result = std::move(id_clean);
      res.noisy.result = std::move(id_noisy);
      for (auto* o : {&res.noise_free, &res.noisy}) {
        const auto& f = o->result.response.freq_hz;
        o->af_model = plant::accelerance(opt.plant, f);
        o->frf_model = plant::force_rate_frf(opt.plant, f);
        o->voltage_model = plant::accel_over_voltage(plant::linearize_mid_stroke(opt.plant), f);
      }
      if (opt.keep_histories) {
        const signal::IntegratedMotion mot =
            signal::integrate_band_limited(a_ref, dt, band.lo_hz, band.hi_hz);
        res.a_ref_m_s2 = a_ref;
        res.d_ref_m = mot.displacement;
        res.v_ref_m_s = mot.velocity;
      }
    }
  }
  return res;
}

}  // namespace shakelab::experiments

#include "engine/experiments/paper_section4.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "engine/control/classical.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/plant/linear_model.hpp"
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

// One closed-loop (or feed-forward) run on the simulator, with the stroke interlock of the
// real-time loop: the run stops at the first sample whose measured |x| exceeds the limit.
struct RunOut {
  double rms = 0.0, rms_meas = 0.0;
  RunStatus status = RunStatus::kCompleted;
  std::string reason;
  double stop_t = 0.0, peak_x = 0.0;
  std::vector<double> a_meas;  // for the classical iteration
  RunHistory hist;
};

RunOut run_once(io::SimulatedPlant& plant, control::CycleController& c,
                const std::vector<control::Setpoint>& sp, double stroke_limit_m, bool keep,
                const control::FlTvcController* fl) {
  plant.reset();
  c.reset();
  const std::size_t n = sp.size();
  const double dt = plant.dt_s();
  const double aw = plant.params().hydraulic.area_m2;
  RunOut out;
  out.a_meas.assign(n, 0.0);
  if (keep) {
    out.hist.a_m_s2.reserve(n);
    out.hist.x_m.reserve(n);
    out.hist.u_v.reserve(n);
    out.hist.spool_m.reserve(n);
    out.hist.dp_n_s.reserve(n);
    if (fl) out.hist.y_des_m.reserve(n);
  }
  double e2 = 0.0, em2 = 0.0;
  std::size_t done = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const io::Measurements m = plant.read();
    if (!(std::abs(m.x_m) <= stroke_limit_m)) {  // also catches NaN
      out.status = RunStatus::kAborted;
      out.reason = "stroke_limit";
      break;
    }
    const auto& s = plant.true_state();
    const double a_true = plant.true_table_accel_m_s2();
    const double e = sp[i].a_ref_m_s2 - a_true;
    const double em = sp[i].a_ref_m_s2 - m.a_m_s2;
    e2 += e * e;
    em2 += em * em;
    out.a_meas[i] = m.a_m_s2;
    out.peak_x = std::max(out.peak_x, std::abs(s.table_x_m()));
    const double f0 = aw * (s.p1_pa - s.p2_pa);
    const double u = c.update(m, sp[i]);
    plant.write(u);
    if (keep) {
      out.hist.a_m_s2.push_back(a_true);
      out.hist.x_m.push_back(s.table_x_m());
      out.hist.u_v.push_back(u);
      out.hist.spool_m.push_back(s.spool_m);
      if (fl) out.hist.y_des_m.push_back(fl->last().y_des_m);
    }
    plant.advance();
    if (keep) {
      const auto& s1 = plant.true_state();
      out.hist.dp_n_s.push_back((aw * (s1.p1_pa - s1.p2_pa) - f0) / dt);
    }
    ++done;
  }
  out.stop_t = static_cast<double>(done) * dt;
  const double nd = static_cast<double>(std::max<std::size_t>(done, 1));
  out.rms = std::sqrt(e2 / nd);
  out.rms_meas = std::sqrt(em2 / nd);
  return out;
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

control::FlParams fl_params(const sysid::HydraulicEstimate& est, const plant::PlantParams& pp) {
  const auto& h = pp.hydraulic;  // only the known quantities: v0, Ps, PR, valve limit
  return control::FlParams::from_estimate(est, h.chamber_volume_m3, h.supply_pressure_pa,
                                          h.return_pressure_pa, h.valve_input_limit_v);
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

}  // namespace

Section4Result run_paper_section4(const Section4Options& opt) {
  if (opt.seeds < 1 || opt.classical_iterations < 1 || !(opt.stroke_limit_m > 0.0) ||
      !(opt.stroke_limit_m < opt.plant.hydraulic.end_stop_m())) {
    std::ostringstream os;
    os << "paper_section4: seeds=" << opt.seeds
       << " (>= 1), classical_iterations=" << opt.classical_iterations
       << " (>= 1), stroke_limit_m=" << opt.stroke_limit_m << " (in (0, "
       << opt.plant.hydraulic.end_stop_m() << "))";
    throw std::invalid_argument(os.str());
  }
  Section4Result res;
  res.options = opt;
  res.dt_s = opt.plant.dt_s;
  const double dt = opt.plant.dt_s;

  const char* names[] = {"fl_no_tvc",       "fl_tvc",
                         "fl_tvc_noise",    "fl_tvc_noise_high_gains",
                         "classical_iter1", "classical_iter5"};
  const double paper[] = {0.55, 0.087, 0.403, 0.1154, 1.484, 0.0};
  for (int i = 0; i < 6; ++i) {
    if (!wanted(opt, names[i])) continue;
    ScenarioOutcome sc;
    sc.name = names[i];
    sc.paper_m_s2 = paper[i];
    res.scenarios.push_back(std::move(sc));
  }
  auto scenario = [&](const char* name) -> ScenarioOutcome* {
    for (auto& s : res.scenarios)
      if (s.name == name) return &s;
    return nullptr;
  };

  io::SimulatedPlant plant(opt.plant);
  for (int rep = 0; rep < opt.seeds; ++rep) {
    const std::uint64_t seed = opt.base_seed + static_cast<std::uint64_t>(rep);
    const bool first = rep == 0;
    const bool keep = first && opt.keep_histories;

    // --- Identification (3.2): noise-free with H1, noisy with Hv.
    sysid::IdentificationSettings ids = opt.identification;
    ids.seed = seed;
    ids.estimator = sysid::Estimator::kH1;
    plant.set_noise({false, seed});
    auto t0 = Clock::now();
    sysid::IdentificationResult id_clean = sysid::identify(plant, ids, opt.plant);
    res.noise_free.wall_time_s.push_back(seconds_since(t0));
    add_hydraulic_rows(res.noise_free, id_clean.hydraulics, opt.plant, false);

    ids.estimator = sysid::Estimator::kHv;
    plant.set_noise({true, seed * 7919 + 1});
    sysid::HydraulicLsOptions ls;
    ls.lowpass_hz = 50.0;  // zero-phase low-pass of the regressors when noisy (model.md)
    t0 = Clock::now();
    sysid::IdentificationResult id_noisy = sysid::identify(plant, ids, opt.plant, ls);
    res.noisy.wall_time_s.push_back(seconds_since(t0));
    add_hydraulic_rows(res.noisy, id_noisy.hydraulics, opt.plant, true);

    // --- Reference (4.1) and its drift-free integrals for the TVC.
    signal::RandomReferenceSpec rs = opt.reference;
    rs.dt_s = dt;
    rs.seed = seed;
    const std::vector<double> a_ref = signal::random_reference(rs);
    const signal::IntegratedMotion mot = signal::integrate_band_limited(
        a_ref, dt, opt.integration_band_lo_hz, opt.integration_band_hi_hz);

    // --- Drives (3.3): one per identification; classical d0 (4.2).
    const auto dp_clean = control::fl_drive(a_ref, dt, id_clean.response, opt.convolution);
    const auto dp_noisy = control::fl_drive(a_ref, dt, id_noisy.response, opt.convolution);
    const auto sp_clean =
        control::make_fl_setpoints(a_ref, mot.velocity, mot.displacement, dp_clean);
    const auto sp_noisy =
        control::make_fl_setpoints(a_ref, mot.velocity, mot.displacement, dp_noisy);

    auto run_fl = [&](const char* name, const sysid::IdentificationResult& id,
                      const std::vector<control::Setpoint>& sp, bool noise, bool tvc,
                      control::TvcGains gains, std::uint64_t noise_seed,
                      const std::vector<double>& drive) {
      ScenarioOutcome* sc = scenario(name);
      if (!sc) return;
      control::FlTvcOptions o;
      o.dt_s = dt;
      o.tvc_enabled = tvc;
      o.gains = gains;
      o.velocity_crossover_hz = opt.velocity_crossover_hz;
      control::FlTvcController c(fl_params(id.hydraulics, opt.plant), o);
      plant.set_noise({noise, noise_seed});
      const auto t = Clock::now();
      RunOut r = run_once(plant, c, sp, opt.stroke_limit_m, keep, &c);
      record(*sc, std::move(r), seconds_since(t), keep);
      if (keep) sc->drive = drive;
    };
    const std::uint64_t ns = seed * 104729;
    run_fl("fl_no_tvc", id_clean, sp_clean, false, false, opt.gains, ns + 1, dp_clean);
    run_fl("fl_tvc", id_clean, sp_clean, false, true, opt.gains, ns + 2, dp_clean);
    run_fl("fl_tvc_noise", id_noisy, sp_noisy, true, true, opt.gains, ns + 3, dp_noisy);
    run_fl("fl_tvc_noise_high_gains", id_noisy, sp_noisy, true, true, opt.high_gains, ns + 4,
           dp_noisy);

    // --- Classical method (4.2), noise-free, voltage IF from the noise-free H1.
    ScenarioOutcome* c1 = scenario("classical_iter1");
    ScenarioOutcome* c5 = scenario("classical_iter5");
    if (c1 || c5) {
      plant.set_noise({false, ns + 5});
      control::FeedForwardController ff;
      std::vector<double> drive =
          control::classical_initial_drive(a_ref, dt, id_clean.voltage_response, opt.convolution);
      const int iters = c5 ? opt.classical_iterations : 1;
      for (int it = 1; it <= iters; ++it) {
        const auto sp = control::make_feedforward_setpoints(a_ref, drive);
        const auto t = Clock::now();
        const bool keep_this = keep && (it == 1 || it == iters);
        RunOut r = run_once(plant, ff, sp, opt.stroke_limit_m, keep_this, nullptr);
        const double wall = seconds_since(t);
        std::vector<double> a_meas = r.a_meas;
        if (it == 1 && c1) {
          record(*c1, RunOut(r), wall, keep);
          if (keep) c1->drive = drive;
        }
        if (it == iters && c5) {
          record(*c5, std::move(r), wall, keep);
          if (keep) c5->drive = drive;
        }
        if (it < iters) {
          drive = control::classical_next_drive(drive, a_ref, a_meas, opt.classical_gain, dt,
                                                id_clean.voltage_response, opt.convolution);
        }
      }
    }

    if (first) {
      res.reference = signal::reference_stats(a_ref, dt, opt.integration_band_lo_hz,
                                              opt.integration_band_hi_hz);
      res.noise_free.result = std::move(id_clean);
      res.noisy.result = std::move(id_noisy);
      for (auto* o : {&res.noise_free, &res.noisy}) {
        const auto& f = o->result.response.freq_hz;
        o->af_model = plant::accelerance(opt.plant, f);
        o->frf_model = plant::force_rate_frf(opt.plant, f);
        o->voltage_model = plant::accel_over_voltage(plant::linearize_mid_stroke(opt.plant), f);
      }
      if (opt.keep_histories) {
        res.a_ref_m_s2 = a_ref;
        res.d_ref_m = mot.displacement;
        res.v_ref_m_s = mot.velocity;
      }
    }
  }
  return res;
}

}  // namespace shakelab::experiments

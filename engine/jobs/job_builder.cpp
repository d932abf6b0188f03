#include "engine/jobs/job_builder.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/control/classical.hpp"
#include "engine/control/drive.hpp"
#include "engine/control/feedback_linearization.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/control/response_shaping.hpp"
#include "engine/signal/fft.hpp"
#include "engine/signal/integration.hpp"
#include "engine/sysid/excitation.hpp"

namespace shakelab::jobs {

KnownPlant KnownPlant::from(const plant::PlantParams& p) {
  KnownPlant k;
  k.dt_s = p.dt_s;
  k.chamber_volume_m3 = p.hydraulic.chamber_volume_m3;
  k.supply_pressure_pa = p.hydraulic.supply_pressure_pa;
  k.return_pressure_pa = p.hydraulic.return_pressure_pa;
  k.valve_limit_v = p.hydraulic.valve_input_limit_v;
  k.end_stop_m = p.hydraulic.end_stop_m();
  return k;
}

control::DriveConvolution convolution_of(control::Variant v) {
  // The paper convolves circularly over the block; the wrap of the building's response tail
  // back to t = 0 is a force bias that makes the table drift (model.md). Zero padding removes it.
  return v == control::Variant::kPaper ? control::DriveConvolution::kCircular
                                       : control::DriveConvolution::kLinear;
}

namespace {

void require_identification(const sysid::IdentificationResult* ident, const char* kind) {
  if (!ident) {
    std::ostringstream m;
    m << "controller kind " << kind << " needs an identification";
    throw std::invalid_argument(m.str());
  }
}

}  // namespace

std::unique_ptr<rt::Job> build_run_job(const RunInputs& in, const KnownPlant& known,
                                       const sysid::IdentificationResult* ident, std::uint64_t id) {
  auto job = std::make_unique<rt::Job>();
  job->kind = rt::JobKind::kRun;
  job->id = id;
  job->level_scale = in.level_scale;
  job->fade_in_s = in.fade_in_s;
  job->fade_out_s = in.fade_out_s;
  job->limits = in.limits;
  job->limits.valve_limit_v = known.valve_limit_v;
  job->velocity_crossover_hz = in.controller.velocity_crossover_hz;
  job->piston_area_m2 = ident ? ident->hydraulics.area_m2 : 5.9e-3;

  const auto& a = in.a_ref_m_s2;
  using control::ControllerKind;
  switch (in.controller.kind) {
    case ControllerKind::kFlTvc:
    case ControllerKind::kFl: {
      require_identification(ident, "fl_tvc/fl");
      const auto motion =
          signal::integrate_band_limited(a, known.dt_s, in.band_lo_hz, in.band_hi_hz);
      const bool improved = in.controller.variant == control::Variant::kImproved;
      // Improved: the IF advanced one step and frequency-smoothed above 20 Hz
      // (control/response_shaping.hpp), then convolved linearly.
      const control::ResponseShaping shaping;
      const auto dp =
          control::fl_drive(a, known.dt_s,
                            improved ? control::shape_response(ident->response, known.dt_s, shaping)
                                     : ident->response,
                            convolution_of(in.controller.variant));
      job->setpoints = control::make_fl_setpoints(a, motion.velocity, motion.displacement, dp);
      const auto fl = control::FlParams::from_estimate(
          ident->hydraulics, known.chamber_volume_m3, known.supply_pressure_pa,
          known.return_pressure_pa, known.valve_limit_v);
      job->controller = std::make_unique<control::FlTvcController>(
          fl, control::FlTvcOptions::from_config(in.controller, known.dt_s));
      job->has_tvc = in.controller.kind == ControllerKind::kFlTvc;
      break;
    }
    case ControllerKind::kClassical: {
      require_identification(ident, "classical");
      std::vector<double> drive = in.drive_v.empty() ? control::classical_initial_drive(
                                                           a, known.dt_s, ident->voltage_response,
                                                           convolution_of(in.controller.variant))
                                                     : in.drive_v;
      if (drive.size() != a.size())
        throw std::invalid_argument("classical drive and reference lengths differ");
      job->setpoints = control::make_feedforward_setpoints(a, drive);
      job->controller = std::make_unique<control::FeedForwardController>();
      break;
    }
    case ControllerKind::kOpenLoop: {
      if (in.drive_v.empty()) throw std::invalid_argument("open_loop needs a drive");
      std::vector<double> aref = a;
      aref.resize(in.drive_v.size(), 0.0);
      job->setpoints = control::make_feedforward_setpoints(aref, in.drive_v);
      job->controller = std::make_unique<control::FeedForwardController>();
      break;
    }
  }
  job->prepare(known.dt_s, known.end_stop_m);
  return job;
}

std::unique_ptr<rt::Job> build_identification_job(const sysid::IdentificationSettings& s,
                                                  const KnownPlant& known,
                                                  const rt::InterlockLimits& limits,
                                                  std::uint64_t id) {
  sysid::validate(s, known.dt_s);
  const auto u = sysid::identification_excitation(s, known.dt_s);
  const std::vector<double> zero(u.size(), 0.0);
  auto job = std::make_unique<rt::Job>();
  job->kind = rt::JobKind::kIdentification;
  job->id = id;
  job->setpoints = control::make_feedforward_setpoints(zero, u);
  job->controller = std::make_unique<control::FeedForwardController>();
  job->limits = limits;
  job->limits.valve_limit_v = known.valve_limit_v;
  job->limits.rms_abort_m_s2 = 0.0;  // nothing to track
  job->prepare(known.dt_s, known.end_stop_m);
  return job;
}

sysid::IdentificationRecord identification_record(const rt::Job& job,
                                                  const sysid::IdentificationSettings& s) {
  const double dt = job.recording.t.size() > 1 ? job.recording.t[1] - job.recording.t[0] : 1e-4;
  const std::size_t per_block = sysid::block_samples(s, dt);
  const std::size_t n = per_block * static_cast<std::size_t>(s.blocks);
  if (job.samples_executed < n || job.recording.samples < n) {
    std::ostringstream m;
    m << "identification recorded " << job.samples_executed << " of " << n << " samples";
    throw std::runtime_error(m.str());
  }
  sysid::IdentificationRecord rec;
  rec.allocate(s.blocks, per_block, dt);
  const auto& r = job.recording;
  std::copy_n(r.u.begin(), n, rec.u_v.begin());
  std::copy_n(r.a.begin(), n, rec.a_m_s2.begin());
  std::copy_n(r.p1.begin(), n, rec.p1_pa.begin());
  std::copy_n(r.p2.begin(), n, rec.p2_pa.begin());
  std::copy_n(r.x.begin(), n, rec.x_m.begin());
  std::copy_n(r.ysp.begin(), n, rec.spool_m.begin());
  std::copy_n(r.load_cell.begin(), n, rec.load_cell_n.begin());
  return rec;
}

RunMetrics run_metrics(const rt::Job& job, double dt_s) {
  RunMetrics m;
  const auto& r = job.recording;
  const std::size_t n = std::min(job.samples_executed, r.samples);
  m.duration_s = static_cast<double>(n) * dt_s;
  if (n == 0) return m;
  double se = 0, sr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    se += r.err[i] * r.err[i];
    sr += r.aref[i] * r.aref[i];
    m.accel_error_peak_m_s2 = std::max(m.accel_error_peak_m_s2, std::abs(r.err[i]));
    m.peak_displacement_m = std::max(m.peak_displacement_m, std::abs(r.x[i]));
    m.peak_accel_m_s2 = std::max(m.peak_accel_m_s2, std::abs(r.a[i]));
    m.reference_peak_accel_m_s2 = std::max(m.reference_peak_accel_m_s2, std::abs(r.aref[i]));
  }
  m.accel_error_rms_m_s2 = std::sqrt(se / static_cast<double>(n));
  m.accel_error_rms_rel = sr > 0 ? std::sqrt(se / sr) : 0.0;

  // Velocity from the measured acceleration by drift-free band-limited integration: the
  // difference of a noisy displacement would be dominated by sensor noise.
  const std::vector<double> a(r.a.begin(), r.a.begin() + static_cast<std::ptrdiff_t>(n));
  if (n >= 16) {
    const auto motion = signal::integrate_band_limited(a, dt_s, 0.2, std::min(200.0, 0.45 / dt_s));
    for (double v : motion.velocity)
      m.peak_velocity_m_s = std::max(m.peak_velocity_m_s, std::abs(v));
  }

  // Per-band RMS error by Parseval over the tracking phase.
  const std::size_t nfft = signal::next_fast_size(n);
  std::vector<double> e(nfft, 0.0);
  std::copy_n(r.err.begin(), n, e.begin());
  signal::RealFft fft(nfft);
  std::vector<std::complex<double>> E(fft.bins());
  fft.forward(e.data(), E.data());
  const double df = 1.0 / (static_cast<double>(nfft) * dt_s);
  const double edges[][2] = {{0, 1}, {1, 10}, {10, 40}, {40, 80}, {80, 200}};
  for (const auto& b : edges) {
    double p = 0;
    for (std::size_t k = 0; k < E.size(); ++k) {
      const double f = static_cast<double>(k) * df;
      if (f < b[0] || f >= b[1]) continue;
      const bool edge = (k == 0) || (nfft % 2 == 0 && k == E.size() - 1);
      p += (edge ? 1.0 : 2.0) * std::norm(E[k]);
    }
    // sum |e|^2 over n samples = (1/nfft) * sum over the full spectrum.
    m.bands.push_back(
        {b[0], b[1], std::sqrt(p / static_cast<double>(nfft) / static_cast<double>(n))});
  }
  return m;
}

}  // namespace shakelab::jobs

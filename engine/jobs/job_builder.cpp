#include "engine/jobs/job_builder.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/control/classical.hpp"
#include "engine/control/drive.hpp"
#include "engine/control/feedback_linearization.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/control/low_frequency_if.hpp"
#include "engine/control/response_shaping.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/stats.hpp"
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
  k.piston_area_m2 = p.hydraulic.area_m2;
  k.moving_mass_kg = p.structure.table_mass_kg + p.hydraulic.rod_mass_kg +
                     p.structure.storeys * p.structure.storey_mass_kg;
  k.valve_velocity_gain_m_s_v = p.hydraulic.spool_gain_m_v * p.hydraulic.flow_gain() *
                                std::sqrt(0.5 * (k.supply_pressure_pa - k.return_pressure_pa)) /
                                p.hydraulic.area_m2;
  k.spool_time_constant_s = p.hydraulic.spool_time_constant_s;
  k.bulk_modulus_pa = p.hydraulic.bulk_modulus_pa;
  return k;
}

rt::StopModel KnownPlant::stop_model() const {
  rt::StopModel m;
  m.moving_mass_kg = moving_mass_kg;
  m.valve_velocity_gain_m_s_v = valve_velocity_gain_m_s_v;
  m.spool_time_constant_s = spool_time_constant_s;
  m.piston_area_m2 = piston_area_m2;
  m.bulk_modulus_pa = bulk_modulus_pa;
  m.chamber_volume_m3 = chamber_volume_m3;
  return m;
}

rt::StopModel stop_model_from(const sysid::IdentificationResult& ident, const KnownPlant& known) {
  rt::StopModel m = known.stop_model();
  const auto& h = ident.hydraulics;
  if (h.area_m2 > 0.0 && h.spool_gain_m_v > 0.0 && h.flow_gain > 0.0 &&
      h.spool_time_constant_s > 0.0) {
    m.piston_area_m2 = h.area_m2;
    m.spool_time_constant_s = h.spool_time_constant_s;
    if (h.bulk_modulus_pa > 0.0) m.bulk_modulus_pa = h.bulk_modulus_pa;
    m.valve_velocity_gain_m_s_v =
        h.spool_gain_m_v * h.flow_gain *
        std::sqrt(0.5 * (known.supply_pressure_pa - known.return_pressure_pa)) / h.area_m2;
  }
  const auto& r = ident.response;
  std::vector<double> masses;
  for (std::size_t k = 0; k < r.freq_hz.size() && k < r.af.size(); ++k) {
    const bool coherent =
        k < r.coherence.size() && r.coherence[k] >= ident.settings.coherence_floor;
    if (r.freq_hz[k] >= 0.5 && r.freq_hz[k] <= 2.0 && coherent && std::abs(r.af[k]) > 0.0) {
      masses.push_back(1.0 / std::abs(r.af[k]));
    }
  }
  if (!masses.empty()) {
    std::nth_element(masses.begin(), masses.begin() + masses.size() / 2, masses.end());
    m.moving_mass_kg = masses[masses.size() / 2];
  }
  return m;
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
                                       const sysid::IdentificationResult* ident, std::uint64_t id,
                                       PlayedReference* played) {
  auto job = std::make_unique<rt::Job>();
  job->kind = rt::JobKind::kRun;
  job->id = id;
  job->level_scale = in.level_scale;
  // The played reference carries its own fades (played_reference); the loop adds none.
  job->fade_in_s = 0.0;
  job->fade_out_s = 0.0;
  job->limits = in.limits;
  job->limits.valve_limit_v = known.valve_limit_v;
  job->velocity_crossover_hz = in.controller.velocity_crossover_hz;
  job->piston_area_m2 = ident ? ident->hydraulics.area_m2 : 5.9e-3;
  job->stop_model = ident ? stop_model_from(*ident, known) : known.stop_model();

  using control::ControllerKind;
  PlayedReference pr;
  if (in.controller.kind == ControllerKind::kOpenLoop || in.a_ref_m_s2.empty()) {
    pr.a_m_s2 = in.a_ref_m_s2;
    pr.reason = "played as given: an open-loop drive is never faded";
  } else {
    pr = played_reference(in.a_ref_m_s2, known.dt_s, in.fade_in_s, in.fade_out_s, in.rest_tolerance,
                          in.band_lo_hz, in.band_hi_hz);
  }
  const auto& a = pr.a_m_s2;
  switch (in.controller.kind) {
    case ControllerKind::kFlTvc:
    case ControllerKind::kFl: {
      require_identification(ident, "fl_tvc/fl");
      signal::IntegratedMotion motion;
      if (in.rest_to_rest) {
        auto m = signal::integrate_from_rest(a, known.dt_s);
        motion.velocity = std::move(m.velocity);
        motion.displacement = std::move(m.displacement);
      } else {
        motion = signal::integrate_band_limited(a, known.dt_s, in.band_lo_hz, in.band_hi_hz);
      }
      const bool improved = in.controller.variant == control::Variant::kImproved;
      // Improved: the IF advanced and frequency-smoothed as in.controller.if_shaping says
      // (control/response_shaping.hpp), then convolved linearly.
      const sysid::FrequencyResponse response =
          in.low_frequency_model ? control::extend_low_frequency(ident->response) : ident->response;
      if (!in.fl_drive_n_s.empty() && in.fl_drive_n_s.size() != a.size())
        throw std::invalid_argument("the given FL drive and the reference lengths differ");
      const auto dp =
          !in.fl_drive_n_s.empty()
              ? in.fl_drive_n_s
              : control::fl_drive(a, known.dt_s,
                                  improved ? control::shape_response(response, known.dt_s,
                                                                     in.controller.if_shaping)
                                           : response,
                                  convolution_of(in.controller.variant));
      job->setpoints = control::make_fl_setpoints(a, motion.velocity, motion.displacement, dp);
      const auto fl = control::FlParams::from_estimate(
          ident->hydraulics, known.chamber_volume_m3, known.supply_pressure_pa,
          known.return_pressure_pa, known.valve_limit_v);
      job->controller = std::make_unique<control::FlTvcController>(
          fl, control::FlTvcOptions::from_config(in.controller, known.dt_s));
      job->has_reference_motion = true;
      job->stop_actuation = rt::StopActuation::kForceRate;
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
      // The drive plays a_ref: its motion, integrated without drift, is what a stop fades.
      const auto motion =
          signal::integrate_band_limited(a, known.dt_s, in.band_lo_hz, in.band_hi_hz);
      for (std::size_t i = 0; i < job->setpoints.size(); ++i) {
        job->setpoints[i].d_ref_m = motion.displacement[i];
        job->setpoints[i].v_ref_m_s = motion.velocity[i];
      }
      job->has_reference_motion = true;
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
  if (played) *played = std::move(pr);
  return job;
}

std::unique_ptr<rt::Job> build_identification_job(const sysid::IdentificationSettings& s,
                                                  const KnownPlant& known,
                                                  const rt::InterlockLimits& limits,
                                                  std::uint64_t id) {
  sysid::validate(s, known.dt_s);
  // The rest record (valve at null) comes first: the noise floor is measured before the
  // table is excited (issue 19).
  std::vector<double> u(sysid::rest_samples(s, known.dt_s), 0.0);
  const auto ex = sysid::identification_excitation(s, known.dt_s);
  u.insert(u.end(), ex.begin(), ex.end());
  const std::vector<double> zero(u.size(), 0.0);
  auto job = std::make_unique<rt::Job>();
  job->kind = rt::JobKind::kIdentification;
  job->id = id;
  job->setpoints = control::make_feedforward_setpoints(zero, u);
  job->controller = std::make_unique<control::FeedForwardController>();
  job->limits = limits;
  job->limits.valve_limit_v = known.valve_limit_v;
  job->limits.rms_abort_m_s2 = 0.0;  // nothing to track
  job->stop_model = known.stop_model();
  job->prepare(known.dt_s, known.end_stop_m);
  return job;
}

sysid::IdentificationRecord identification_record(const rt::Job& job,
                                                  const sysid::IdentificationSettings& s) {
  const double dt = job.recording.t.size() > 1 ? job.recording.t[1] - job.recording.t[0] : 1e-4;
  const std::size_t per_block = sysid::block_samples(s, dt);
  const std::size_t nr = sysid::rest_samples(s, dt);
  const std::size_t n = per_block * static_cast<std::size_t>(s.blocks);
  if (job.samples_executed < nr + n || job.recording.samples < nr + n) {
    std::ostringstream m;
    m << "identification recorded " << job.samples_executed << " of " << nr + n << " samples";
    throw std::runtime_error(m.str());
  }
  sysid::IdentificationRecord rec;
  rec.allocate(s.blocks, per_block, dt);
  const auto& r = job.recording;
  auto copy = [&](const std::vector<double>& src, std::vector<double>& rest,
                  std::vector<double>* blocks) {
    rest.assign(src.begin(), src.begin() + static_cast<std::ptrdiff_t>(nr));
    if (blocks) std::copy_n(src.begin() + static_cast<std::ptrdiff_t>(nr), n, blocks->begin());
  };
  std::vector<double> unused;
  copy(r.u, unused, &rec.u_v);
  copy(r.a, rec.rest.a_m_s2, &rec.a_m_s2);
  copy(r.p1, rec.rest.p1_pa, &rec.p1_pa);
  copy(r.p2, rec.rest.p2_pa, &rec.p2_pa);
  copy(r.x, rec.rest.x_m, &rec.x_m);
  copy(r.ysp, rec.rest.spool_m, &rec.spool_m);
  copy(r.load_cell, unused, &rec.load_cell_n);
  return rec;
}

}  // namespace shakelab::jobs

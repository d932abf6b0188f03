#include "server/lab/job_work.hpp"

#include <spdlog/spdlog.h>

#include "api/identification_request.hpp"
#include "api/mapping.hpp"
#include "api/problem.hpp"
#include "api/run_request.hpp"
#include "engine/control/classical.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/plant_setup.hpp"
#include "engine/sysid/identification.hpp"
#include "server/lab/reference_builder.hpp"
#include "server/lab/settings.hpp"

namespace shakelab::server::lab {
using nlohmann::json;

namespace {

std::optional<Fault> fault_of(const rt::Job& job) {
  if (job.status != rt::JobStatus::kAborted || job.abort.trip.reason == rt::TripReason::kOperator)
    return std::nullopt;
  return Fault{rt::to_string(job.abort.trip.reason), api::trip_detail(job.abort.trip),
               storage::now_rfc3339()};
}

api::RunMetricsView to_view(const jobs::RunMetrics& m, const api::SpecDocument& spec) {
  api::RunMetricsView v;
  v.accel_error_rms_m_s2 = m.accel_error_rms_m_s2;
  v.accel_error_peak_m_s2 = m.accel_error_peak_m_s2;
  v.accel_error_rms_rel = m.accel_error_rms_rel;
  v.peak_displacement_m = m.peak_displacement_m;
  v.peak_velocity_m_s = m.peak_velocity_m_s;
  v.peak_accel_m_s2 = m.peak_accel_m_s2;
  v.reference_peak_accel_m_s2 = m.reference_peak_accel_m_s2;
  v.duration_s = m.duration_s;
  for (const auto& b : m.bands) v.band_rms_error.push_back({b.lo_hz, b.hi_hz, b.rms_m_s2});
  if (spec.acceptance.accel_error_rms_m_s2)
    v.acceptance_passed = m.accel_error_rms_m_s2 <= *spec.acceptance.accel_error_rms_m_s2;
  return v;
}

}  // namespace

JobEnd JobWork::operator()(const JobTicket& t, JobControl& control) {
  return t.kind == rt::JobKind::kIdentification ? identification(t.id, control)
                                                : run(t.id, control);
}

void JobWork::fail(const JobTicket& t, const std::string& why) {
  if (t.kind == rt::JobKind::kIdentification)
    writer_.identification_failed(t.id, why);
  else
    writer_.run_failed(t.id, why);
}

JobEnd JobWork::identification(std::int64_t id, JobControl& control) {
  auto rec = archive_.identifications().get(id);
  if (!rec) return {"failed", std::nullopt};
  const auto req = api::parse_identification_request(json::parse(rec->request), cfg_.identification,
                                                     identification_limits(cfg_));
  writer_.identification_running(id);
  const auto known = jobs::KnownPlant::from(cfg_.plant);
  auto job = jobs::build_identification_job(req.settings, known, interlock_limits(cfg_),
                                            static_cast<std::uint64_t>(id));
  job->on_start = jobs::start_from_rest(simulation_, {req.simulation.noise, req.simulation.seed});
  control.begin_pass(0, 1);
  auto done = control.executor().execute(std::move(job));
  if (done->status == rt::JobStatus::kRefused)
    throw std::runtime_error("the loop refused the identification (busy or in fault)");
  if (done->status != rt::JobStatus::kCompleted) {
    const std::string why = "identification stopped: " + api::trip_detail(done->abort.trip);
    spdlog::error("identification {} failed: {}", id, why);
    writer_.identification_failed(id, why);
    return {"failed", fault_of(*done)};
  }
  // Post-processing runs here, off the loop.
  const auto record = jobs::identification_record(*done, req.settings);
  done.reset();
  auto result = std::make_shared<const sysid::IdentificationResult>(
      sysid::identify_from_record(record, req.settings, cfg_.plant));
  writer_.identification_completed(id, *result);
  identifications_.put(id, result);
  spdlog::info("identification {} completed: min coherence {:.3f} in {}-{} Hz", id,
               result->quality.min_coherence_in_band, result->quality.band_lo_hz,
               result->quality.band_hi_hz);
  return {"completed", std::nullopt};
}

JobEnd JobWork::run(std::int64_t id, JobControl& control) {
  auto rec = archive_.runs().get(id);
  if (!rec) return {"failed", std::nullopt};
  const auto srec = archive_.specs().get(rec->spec_id);
  if (!srec) throw api::not_found("spec " + std::to_string(rec->spec_id) + " does not exist");
  const auto spec = api::parse_spec(json::parse(srec->document), spec_limits(cfg_));
  const auto rq = api::parse_run_request(json::parse(rec->request));
  std::shared_ptr<const sysid::IdentificationResult> ident;
  if (rec->identification_id) ident = identifications_.get(*rec->identification_id);
  if (control.abort_requested()) {
    writer_.run_aborted_before_start(id);
    return {"aborted", std::nullopt};
  }
  writer_.run_running(id);

  const double dt = cfg_.plant.dt_s;
  const auto ref = build_reference(spec, dt);
  jobs::RunInputs in;
  in.a_ref_m_s2 = ref.a_m_s2;
  in.band_lo_hz = ref.band_lo_hz;
  in.band_hi_hz = ref.band_hi_hz;
  in.controller = spec.controller.config;
  in.level_scale = api::level_gain(spec.level_db);
  in.fade_in_s = cfg_.controller.fade_in_s;
  in.fade_out_s = cfg_.controller.fade_out_s;
  in.limits = interlock_limits(cfg_);
  in.limits.rms_abort_m_s2 = spec.acceptance.abort_accel_error_rms_m_s2.value_or(0.0);
  if (spec.controller.config.kind == control::ControllerKind::kOpenLoop) {
    in.drive_v = drive_at(spec.controller.drive, dt);
    in.fade_in_s = in.fade_out_s = 0.0;  // a drive file is played as is
  }
  const auto known = jobs::KnownPlant::from(cfg_.plant);
  const int iterations = spec.controller.config.kind == control::ControllerKind::kClassical
                             ? std::max(1, spec.controller.config.classical_iterations)
                             : 1;
  const io::NoiseSettings noise{rq.simulation && rq.simulation->noise,
                                rq.simulation ? rq.simulation->seed : 1};
  std::unique_ptr<rt::Job> done;
  json iteration_log = json::array();
  for (int it = 0; it < iterations; ++it) {
    auto job = jobs::build_run_job(in, known, ident.get(), static_cast<std::uint64_t>(id));
    job->on_start = jobs::start_from_rest(simulation_, noise);
    if (rq.pace)
      job->pacing = *rq.pace == api::Pace::kRealtime ? rt::Pacing::kRealtime : rt::Pacing::kFast;
    control.begin_pass(it, iterations);
    done = control.executor().execute(std::move(job));
    if (done->status == rt::JobStatus::kRefused)
      throw std::runtime_error("the loop refused the run (busy or in fault)");
    const auto m = jobs::run_metrics(*done, dt);
    iteration_log.push_back({{"iteration", it + 1},
                             {"accel_error_rms_m_s2", m.accel_error_rms_m_s2},
                             {"status", rt::to_string(done->status)}});
    if (done->status != rt::JobStatus::kCompleted || it + 1 == iterations) break;
    if (control.abort_requested()) break;
    // Classical iteration (Section 4.2): d(n+1) = d(n) + k IF (aref - a(n)), over the
    // tracking samples; the measured response is divided by the level the drive was played at.
    // The error is taken against the reference as played (faded in and out), so the fades
    // are not mistaken for tracking error and pumped up pass after pass.
    const auto& r = done->recording;
    const std::size_t n = in.a_ref_m_s2.size();
    std::vector<double> drive(n), a_meas(n, 0.0), a_played(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      drive[i] = done->setpoints[i].u_ff_v;
      if (i < r.samples) {
        a_meas[i] = r.a[i] / in.level_scale;
        a_played[i] = r.aref[i] / in.level_scale;
      }
    }
    in.drive_v = control::classical_next_drive(drive, a_played, a_meas,
                                               spec.controller.config.classical_gain, dt,
                                               ident->voltage_response);
  }

  const auto m = jobs::run_metrics(*done, dt);
  json metrics = api::to_json(to_view(m, spec));
  if (iterations > 1) metrics["iterations"] = iteration_log;
  const auto fault = fault_of(*done);
  const auto status = writer_.run_finished(id, *done, metrics, dt);
  spdlog::info("run {} {}: rms error {:.4f} m/s^2 over {:.2f} s", id, storage::to_string(status),
               m.accel_error_rms_m_s2, m.duration_s);
  return {std::string(storage::to_string(status)), fault};
}

}  // namespace shakelab::server::lab

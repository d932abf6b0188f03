#include "server/lab/job_work.hpp"

#include <cstdio>

#include <spdlog/spdlog.h>

#include "api/engine_reference.hpp"
#include "api/identification_request.hpp"
#include "api/mapping.hpp"
#include "api/problem.hpp"
#include "api/run_outcome.hpp"
#include "api/run_request.hpp"
#include "engine/jobs/plan.hpp"
#include "engine/jobs/plant_setup.hpp"
#include "engine/jobs/reference.hpp"
#include "engine/jobs/verdict.hpp"
#include "server/lab/link_views.hpp"
#include "server/lab/pre_runs.hpp"
#include "server/lab/settings.hpp"

namespace shakelab::server::lab {
using nlohmann::json;

std::optional<Fault> fault_of(rt::JobStatus status, const rt::AbortInfo& abort,
                              const io::LinkMonitor* link) {
  if (status != rt::JobStatus::kAborted || abort.trip.reason == rt::TripReason::kOperator)
    return std::nullopt;
  return Fault{rt::to_string(abort.trip.reason), trip_text(abort.trip, link),
               storage::now_rfc3339()};
}

namespace {

// Every stop is logged with its cause and what the specimen felt (issue 12).
void log_stop(const char* kind, std::int64_t id, const rt::Job& job, const jobs::RunMetrics& m,
              bool interrupted) {
  const auto& s = m.stop;
  const std::string cause =
      interrupted ? std::string("the server's shutdown") : api::trip_detail(job.abort.trip);
  if (!s) {
    spdlog::warn("{} {} stopped at {:.3f} s by {}", kind, id, job.abort.t_s, cause);
    return;
  }
  spdlog::warn(
      "{} {} stopped at {:.3f} s by {}; stop: plan {:.2f} m/s^2 ({}), peak |a| {:.2f} m/s^2 "
      "({:.2f} above the faded reference), valve saturated {:.4f} s, ended at x {:+.4f} m",
      kind, id, s->started_s, cause, s->planned_decel_m_s2, rt::to_string(s->fit),
      s->peak_accel_m_s2, s->peak_stop_accel_m_s2, s->valve_saturated_s, s->final_displacement_m);
}

}  // namespace

bool interrupted_by_shutdown(const rt::Job& done, const JobControl& control) {
  return done.status == rt::JobStatus::kAborted &&
         done.abort.trip.reason == rt::TripReason::kOperator && control.shutting_down();
}

json judged_metrics(const char* kind, std::int64_t id, const api::SpecDocument& spec,
                    const rt::Job& done, const jobs::RunMetrics& m, double dt_s, bool interrupted) {
  json metrics = api::to_json(m);
  const auto verdict =
      jobs::run_verdict(done, m, api::criteria_of(spec), dt_s,
                        interrupted ? jobs::EndCause::kShutdown : jobs::EndCause::kLoop);
  api::add_outcome(metrics, verdict);
  if (done.status == rt::JobStatus::kAborted) log_stop(kind, id, done, m, interrupted);
  return metrics;
}

JobEnd JobWork::operator()(const JobTicket& t, JobControl& control) {
  return t.kind == rt::JobKind::kIdentification ? identification(t.id, control)
                                                : run(t.id, control);
}

void JobWork::fail(const JobTicket& t, const std::string& why) {
  if (t.kind == rt::JobKind::kIdentification)
    writer_.identification_ended(t.id, why, storage::IdentificationStatus::kFailed);
  else
    writer_.run_failed(t.id, why);
}

jobs::PassHooks JobWork::hooks(JobControl& control, io::NoiseSettings noise,
                               std::optional<rt::Pacing> pacing, int first_pass, int total) const {
  jobs::PassHooks h;
  h.prepare = [this, &control, noise, pacing, first_pass, total](rt::Job& job, int index,
                                                                 int count) {
    job.on_start = jobs::start_from_rest(simulation_, noise);
    if (pacing) job.pacing = pacing;
    control.begin_pass(first_pass + index, total > 0 ? total : count);
  };
  h.stop_requested = [&control] { return control.abort_requested(); };
  h.finished = [](const rt::Job& job, int) {
    if (job.status == rt::JobStatus::kRefused)
      throw std::runtime_error(std::string("the loop refused the ") + rt::to_string(job.kind) +
                               " (busy or in fault)");
  };
  return h;
}

JobEnd JobWork::identification(std::int64_t id, JobControl& control) {
  auto rec = archive_.identifications().get(id);
  if (!rec) return {storage::RunStatus::kFailed, std::nullopt};
  const auto req = api::parse_identification_request(json::parse(rec->request), cfg_.identification,
                                                     identification_limits(cfg_));
  writer_.identification_running(id);
  const jobs::IdentificationPlan plan{
      req.settings, interlock_limits(cfg_), {}, static_cast<std::uint64_t>(id)};
  std::shared_ptr<const sysid::IdentificationResult> result;
  try {
    result = std::make_shared<const sysid::IdentificationResult>(jobs::execute_identification(
        plan, cfg_.plant, control.executor(),
        hooks(control, {req.simulation.noise, req.simulation.seed}, std::nullopt)));
  } catch (const jobs::JobStopped& e) {
    // An operator's abort ends it aborted, a shutdown interrupted, an interlock failed, each
    // saying so; nothing of the identification is kept.
    const bool by_command = e.abort.trip.reason == rt::TripReason::kOperator;
    const bool interrupted = by_command && control.shutting_down();
    char at[32];
    std::snprintf(at, sizeof at, "%.3f s", e.abort.t_s);
    const std::string why = interrupted
                                ? std::string("interrupted at ") + at + " by the server's shutdown"
                            : by_command ? std::string("aborted by operator at ") + at
                                         : "identification stopped at " + std::string(at) + ": " +
                                               trip_text(e.abort.trip, link_);
    spdlog::warn("identification {} {}", id, why);
    const auto fault = fault_of(e.status, e.abort, link_);
    control.finishing(fault);
    using storage::IdentificationStatus;
    writer_.identification_ended(id, why,
                                 interrupted  ? IdentificationStatus::kInterrupted
                                 : by_command ? IdentificationStatus::kAborted
                                              : IdentificationStatus::kFailed);
    return {interrupted  ? storage::RunStatus::kInterrupted
            : by_command ? storage::RunStatus::kAborted
                         : storage::RunStatus::kFailed,
            fault};
  }
  control.finishing(std::nullopt);
  writer_.identification_completed(id, *result);
  identifications_.put(id, result);
  spdlog::info("identification {} completed: min coherence {:.3f} in {}-{} Hz", id,
               result->quality.min_coherence_in_band, result->quality.band_lo_hz,
               result->quality.band_hi_hz);
  return {storage::RunStatus::kCompleted, std::nullopt};
}

JobEnd JobWork::run(std::int64_t id, JobControl& control) {
  auto rec = archive_.runs().get(id);
  if (!rec) return {storage::RunStatus::kFailed, std::nullopt};
  const auto srec = archive_.specs().get(rec->spec_id);
  if (!srec) throw api::not_found("spec " + std::to_string(rec->spec_id) + " does not exist");
  const auto spec = api::parse_spec(json::parse(srec->document), spec_limits(cfg_));
  const auto rq = api::parse_run_request(json::parse(rec->request));
  std::shared_ptr<const sysid::IdentificationResult> ident;
  if (rec->identification_id) ident = identifications_.get(*rec->identification_id);
  const auto pre = pre_runs_of(archive_, *rec);
  if (control.abort_requested()) {
    control.finishing(std::nullopt);
    if (control.shutting_down()) {
      const std::string why = "the server shut down before the run started";
      writer_.run_failed(id, why, true);
      for (const auto& p : pre) writer_.run_failed(p.id, why, true);
      return {storage::RunStatus::kInterrupted, std::nullopt};
    }
    writer_.run_aborted_before_start(id);
    for (const auto& p : pre) writer_.run_aborted_before_start(p.id);
    return {storage::RunStatus::kAborted, std::nullopt};
  }
  writer_.run_running(id);

  const double dt = cfg_.plant.dt_s;
  jobs::RunInputs in = api::run_inputs(spec, dt, spec_limits(cfg_));
  in.level_scale = api::level_gain(rec->level_db);  // the run's level (POST /runs level_db)
  // One fade policy (jobs::played_reference): a reference at rest at both ends, a conditioned
  // record among them, is played as given; any other is faded rest-to-rest.
  in.fade_in_s = cfg_.controller.fade_in_s;
  in.fade_out_s = cfg_.controller.fade_out_s;
  in.rest_tolerance = cfg_.controller.rest_tolerance;
  in.limits = interlock_limits(cfg_);
  in.limits.rms_abort_m_s2 = spec.acceptance.abort_accel_error_rms_m_s2.value_or(0.0);
  if (spec.controller.config.kind == control::ControllerKind::kOpenLoop)
    in.fade_in_s = in.fade_out_s = 0.0;  // a drive file is played as is
  std::optional<rt::Pacing> pacing;
  if (rq.pace) pacing = *rq.pace;
  const io::NoiseSettings noise{rq.simulation && rq.simulation->noise,
                                rq.simulation ? rq.simulation->seed : 1};
  auto plan = jobs::plan_run(std::move(in), static_cast<std::uint64_t>(id));
  const int first_pass = static_cast<int>(pre.size());
  const int passes = first_pass + plan.passes;
  json pre_log = json::array();
  if (!pre.empty() && ident) {  // pre-runs are admitted for FL specs only, which have one
    const PreRunContext c{id, spec, *ident, pre, noise, pacing, passes};
    if (auto end = pre_runs(c, plan.inputs, control, pre_log)) return *end;
  }
  auto outcome =
      jobs::execute_run(plan, jobs::KnownPlant::from(cfg_.plant), ident.get(), control.executor(),
                        hooks(control, noise, pacing, first_pass, passes));
  rt::Job& done = *outcome.last;
  const auto& m = outcome.passes.back().metrics;
  // An abort command the server sent while shutting down is an interruption, not an operator's.
  const bool interrupted = interrupted_by_shutdown(done, control);
  json metrics = judged_metrics("run", id, spec, done, m, dt, interrupted);
  if (plan.passes > 1) {
    json log = json::array();
    for (const auto& p : outcome.passes)
      log.push_back({{"iteration", p.index + 1},
                     {"accel_error_rms_m_s2", p.metrics.accel_error_rms_m_s2},
                     {"status", rt::to_string(p.status)}});
    metrics["iterations"] = std::move(log);
  }
  if (!pre_log.empty()) metrics["pre_runs"] = std::move(pre_log);
  const auto fault = fault_of(done.status, done.abort, link_);
  control.finishing(fault);
  const auto status = writer_.run_finished(id, done, metrics, dt, interrupted);
  spdlog::info("run {} {}: rms error {:.4f} m/s^2 over {:.2f} s", id, storage::to_string(status),
               m.accel_error_rms_m_s2, m.duration_s);
  return {status, fault};
}

}  // namespace shakelab::server::lab

#include "engine/jobs/plan.hpp"

#include <algorithm>
#include <sstream>

#include "engine/control/classical.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::jobs {

namespace {
std::string stopped_message(const rt::Job& job) {
  std::ostringstream os;
  os << rt::to_string(job.kind) << " job stopped: " << rt::to_string(job.status) << " ("
     << rt::to_string(job.abort.trip.reason) << " at " << job.abort.t_s << " s)";
  return os.str();
}
}  // namespace

JobStopped::JobStopped(const rt::Job& job)
    : std::runtime_error(stopped_message(job)), status(job.status), abort(job.abort) {}

sysid::IdentificationResult execute_identification(const IdentificationPlan& plan,
                                                   const plant::PlantParams& known,
                                                   Executor& executor, const PassHooks& hooks) {
  auto job =
      build_identification_job(plan.settings, KnownPlant::from(known), plan.limits, plan.job_id);
  if (hooks.prepare) hooks.prepare(*job, 0, 1);
  auto done = executor.execute(std::move(job));
  if (hooks.finished) hooks.finished(*done, 0);
  if (done->status != rt::JobStatus::kCompleted) throw JobStopped(*done);
  // Post-processing, off the loop: the record is copied out and the job's buffers freed first.
  const auto record = identification_record(*done, plan.settings);
  done.reset();
  return sysid::identify_from_record(record, plan.settings, known, plan.least_squares);
}

RunPlan plan_run(RunInputs inputs, std::uint64_t job_id) {
  RunPlan p;
  p.passes = inputs.controller.kind == control::ControllerKind::kClassical
                 ? std::max(1, inputs.controller.classical_iterations)
                 : 1;
  p.inputs = std::move(inputs);
  p.job_id = job_id;
  return p;
}

std::vector<double> next_classical_drive(const rt::Job& done, const RunInputs& in,
                                         const sysid::IdentificationResult& ident, double dt_s) {
  const auto& r = done.recording;
  const std::size_t n = done.setpoints.size();
  std::vector<double> drive(n), a_meas(n, 0.0), a_played(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    drive[i] = done.setpoints[i].u_ff_v;
    if (i < r.samples) {
      a_meas[i] = r.a[i] / in.level_scale;
      a_played[i] = r.aref[i] / in.level_scale;
    }
  }
  return control::classical_next_drive(drive, a_played, a_meas, in.controller.classical_gain, dt_s,
                                       ident.voltage_response,
                                       convolution_of(in.controller.variant));
}

RunOutcome execute_run(const RunPlan& plan, const KnownPlant& known,
                       const sysid::IdentificationResult* ident, Executor& executor,
                       const PassHooks& hooks) {
  RunOutcome out;
  RunInputs in = plan.inputs;
  for (int pass = 0; pass < plan.passes; ++pass) {
    if (pass > 0 && hooks.stop_requested && hooks.stop_requested()) break;
    PlayedReference played;
    auto job = build_run_job(in, known, ident, plan.job_id, &played);
    if (hooks.prepare) hooks.prepare(*job, pass, plan.passes);
    out.last = executor.execute(std::move(job));
    if (hooks.finished) hooks.finished(*out.last, pass);
    // Issue 19: the figures against the reference as the user gave it, too.
    auto m = run_metrics(*out.last, known.dt_s);
    add_given_reference_metrics(m, *out.last, played, plan.inputs.a_ref_m_s2,
                                plan.inputs.a_given_m_s2);
    out.passes.push_back({pass, out.last->status, std::move(m)});
    if (out.last->status != rt::JobStatus::kCompleted || pass + 1 == plan.passes) break;
    in.drive_v = next_classical_drive(*out.last, in, *ident, known.dt_s);
  }
  return out;
}

}  // namespace shakelab::jobs

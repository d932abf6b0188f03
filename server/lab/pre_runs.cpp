// Low-level pre-runs that refine the drive (issue 15): each a real, archived run whose request
// names its parent (`parent_run_id`); after each, the FL drive for the next is corrected per
// frequency from its measured error (control/drive_refinement.hpp), and the full-level run
// plays the refined drive. The specimen sees one run at full level.
#include "server/lab/pre_runs.hpp"

#include <algorithm>
#include <span>

#include <spdlog/spdlog.h>

#include "api/json_body.hpp"
#include "api/mapping.hpp"
#include "api/problem.hpp"
#include "api/run_outcome.hpp"
#include "engine/control/drive_refinement.hpp"
#include "engine/control/low_frequency_if.hpp"
#include "engine/jobs/plant_setup.hpp"
#include "server/lab/job_work.hpp"

namespace shakelab::server::lab {
using nlohmann::json;

void check_pre_runs(const api::SpecDocument& spec, const api::RunRequest& rq) {
  if (rq.pre_run_levels_db.empty()) return;
  const auto kind = spec.controller.config.kind;
  if (!spec.reference ||
      (kind != control::ControllerKind::kFlTvc && kind != control::ControllerKind::kFl)) {
    throw api::validation("/pre_runs", std::string("pre-runs refine the drive of an fl or fl_tvc "
                                                   "controller; this spec's controller is ") +
                                           api::to_string(kind));
  }
  for (std::size_t i = 0; i < rq.pre_run_levels_db.size(); ++i) {
    if (!(rq.pre_run_levels_db[i] < spec.level_db)) {
      const std::string p = "/pre_runs/" + std::to_string(i) + "/level_db";
      throw api::validation(p, p + " = " + api::fmt_num(rq.pre_run_levels_db[i]) +
                                   " dB is not below the run's level " +
                                   api::fmt_num(spec.level_db) + " dB");
    }
  }
}

void insert_pre_runs(storage::Archive& archive, const storage::NewRun& run,
                     const api::RunRequest& rq, std::int64_t id) {
  for (double level : rq.pre_run_levels_db) {
    storage::NewRun pr = run;
    pr.level_db = level;
    json q = api::to_json(rq);
    q["level_db"] = level;
    q["pre_runs"] = json::array();
    q["parent_run_id"] = id;
    pr.request = q.dump();
    archive.runs().insert(pr);
  }
}

std::vector<storage::RunRecord> pre_runs_of(storage::Archive& archive,
                                            const storage::RunRecord& run) {
  std::vector<storage::RunRecord> out;
  storage::RunFilter f;
  f.spec_id = run.spec_id;
  for (auto& r : archive.runs().list(f, {500, 0})) {
    const json q = json::parse(r.request, nullptr, false);
    if (q.is_object() && q.value("parent_run_id", std::int64_t{0}) == run.id) out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

std::optional<JobEnd> JobWork::pre_runs(const PreRunContext& c, jobs::RunInputs& in,
                                        JobControl& control, json& log) {
  const double dt = cfg_.plant.dt_s;
  const auto known = jobs::KnownPlant::from(cfg_.plant);
  const double full_scale = in.level_scale;
  const auto& ident = c.ident;
  const auto model =
      in.low_frequency_model ? control::extend_low_frequency(ident.response) : ident.response;
  control::TvcGains gains = c.spec.controller.config.tvc;
  if (c.spec.controller.config.kind == control::ControllerKind::kFl) gains = {0.0, 0.0, 0.0};
  const auto loop =
      control::LoopModel::from(ident.hydraulics, known.chamber_volume_m3, known.supply_pressure_pa,
                               known.return_pressure_pa, gains, dt);
  control::RefinementOptions ro;
  ro.band_lo_hz = in.band_lo_hz;
  ro.band_hi_hz = in.band_hi_hz;
  // The accelerometer's noise floor: what a pre-run's error holds that is not the drive's.
  ro.noise_rms_m_s2 =
      c.noise.enabled ? cfg_.plant.sensors.noise_rms_v * cfg_.plant.sensors.accel_gain_m_s2_v : 0.0;
  const std::size_t n = in.a_ref_m_s2.size();
  for (std::size_t k = 0; k < c.pre.size(); ++k) {
    const auto& p = c.pre[k];
    writer_.run_running(p.id);
    in.level_scale = api::level_gain(p.level_db);
    jobs::PlayedReference played;
    auto job = jobs::build_run_job(in, known, &ident, static_cast<std::uint64_t>(p.id), &played);
    job->on_start = jobs::start_from_rest(simulation_, c.noise);
    job->pacing = c.pacing;
    control.begin_pass(static_cast<int>(k), c.passes);
    auto done = control.executor().execute(std::move(job));
    if (done->status == rt::JobStatus::kRefused)
      throw std::runtime_error("the loop refused pre-run " + std::to_string(p.id));
    auto m = jobs::run_metrics(*done, dt);
    jobs::add_given_reference_metrics(m, *done, played, in.a_ref_m_s2, in.a_given_m_s2);
    const bool completed =
        done->status == rt::JobStatus::kCompleted && done->recording.samples >= n;
    json entry = {{"run_id", p.id},
                  {"level_db", p.level_db},
                  {"status", rt::to_string(done->status)},
                  {"accel_error_rms_m_s2", m.accel_error_rms_m_s2}};
    if (completed) {
      std::vector<double> drive(n);
      for (std::size_t i = 0; i < n; ++i) drive[i] = done->setpoints[i].dp_des_n_s;
      const auto& r = done->recording;
      control::RefinementReport rep;
      in.fl_drive_n_s = control::refine_drive(drive, std::span<const double>(r.aref.data(), n),
                                              std::span<const double>(r.a.data(), n),
                                              in.level_scale, dt, model, loop, ro, &rep);
      entry["refinement"] = {{"error_rms_m_s2", rep.error_rms_m_s2},
                             {"correction_rms_n_s", rep.correction_rms_n_s},
                             {"mean_weight", rep.mean_weight_in_band}};
    }
    const bool interrupted = interrupted_by_shutdown(*done, control);
    json metrics = judged_metrics("pre-run", p.id, c.spec, *done, m, dt, interrupted);
    metrics["parent_run_id"] = c.run_id;
    const auto fault = fault_of(done->status, done->abort, link_);
    const auto status = done->status;
    writer_.run_finished(p.id, *done, metrics, dt, interrupted);
    log.push_back(entry);
    spdlog::info("pre-run {} of run {} at {} dB {}: rms error {:.4f} m/s^2", p.id, c.run_id,
                 p.level_db, rt::to_string(status), m.accel_error_rms_m_s2);
    const bool aborted = control.abort_requested();
    if (!completed || aborted) {
      // The full-level run is not played: it ends naming the pre-run, and so do the pre-runs
      // that were never played. An abort the server's shutdown sent interrupts them all.
      const bool stopped = aborted || status == rt::JobStatus::kAborted;
      const auto end = control.shutting_down() ? ArchiveWriter::Unplayed::kInterrupted
                       : stopped               ? ArchiveWriter::Unplayed::kAborted
                                               : ArchiveWriter::Unplayed::kFailed;
      const std::string why = "pre-run " + std::to_string(p.id) + " at " +
                              api::fmt_num(p.level_db) + " dB ended " +
                              (interrupted ? "interrupted" : rt::to_string(status)) +
                              "; the full-level run was not played";
      for (std::size_t j = k + 1; j < c.pre.size(); ++j)
        writer_.run_unplayed(c.pre[j].id, end, why, json::object());
      json parent{{"pre_runs", log}};
      api::never_passes(parent, why);
      control.finishing(fault);
      writer_.run_unplayed(c.run_id, end, why, parent);
      return JobEnd{end == ArchiveWriter::Unplayed::kInterrupted ? storage::RunStatus::kInterrupted
                    : stopped                                    ? storage::RunStatus::kAborted
                                                                 : storage::RunStatus::kFailed,
                    fault};
    }
  }
  in.level_scale = full_scale;
  return std::nullopt;
}

}  // namespace shakelab::server::lab

#include "server/lab/archive_writer.hpp"

#include "api/mapping.hpp"

#include "server/lab/codec.hpp"
#include "server/lab/link_views.hpp"

namespace shakelab::server::lab {
using storage::now_rfc3339;

void ArchiveWriter::identification_running(std::int64_t id) {
  archive_.identifications().mark_running(id, now_rfc3339());
}

void ArchiveWriter::identification_completed(std::int64_t id,
                                             const sysid::IdentificationResult& result) {
  storage::IdentificationResult ir;
  ir.finished_at = now_rfc3339();
  ir.hydraulics = hydraulics_document(result.hydraulics);
  ir.quality = quality_document(result.quality);
  ir.spectra = to_spectra(result);
  archive_.identifications().complete(id, ir);
}

void ArchiveWriter::identification_ended(std::int64_t id, const std::string& why,
                                         storage::IdentificationStatus status) {
  archive_.identifications().fail(id, now_rfc3339(), why, status);
}

void ArchiveWriter::run_running(std::int64_t id) {
  archive_.runs().mark_running(id, now_rfc3339());
}

void ArchiveWriter::run_aborted_before_start(std::int64_t id) {
  storage::RunResult rr;
  rr.status = storage::RunStatus::kAborted;
  rr.finished_at = now_rfc3339();
  rr.abort_reason = rt::to_string(rt::TripReason::kOperator);
  rr.abort_detail = "aborted before it started";
  rr.abort_time_s = 0.0;
  archive_.runs().finish(id, rr, {});
}

storage::RunStatus ArchiveWriter::run_finished(std::int64_t id, rt::Job& done,
                                               const nlohmann::json& metrics, double dt,
                                               bool interrupted) {
  storage::RunResult rr;
  rr.finished_at = now_rfc3339();
  rr.metrics = metrics.dump();
  switch (done.status) {
    case rt::JobStatus::kCompleted:
      rr.status = storage::RunStatus::kCompleted;
      break;
    case rt::JobStatus::kAborted:
      rr.status = storage::RunStatus::kAborted;
      rr.abort_reason = rt::to_string(done.abort.trip.reason);
      rr.abort_detail = trip_text(done.abort.trip, link_);
      rr.abort_time_s = static_cast<double>(done.abort.at_sample) * dt;
      if (interrupted) {
        rr.status = storage::RunStatus::kInterrupted;
        rr.abort_reason = "shutdown";
        rr.abort_detail =
            "the server shut down during the run (SIGTERM or SIGINT); the run was "
            "stopped safely";
        rr.error = rr.abort_detail;
      }
      break;
    default:
      rr.status = storage::RunStatus::kFailed;
      rr.error = "the loop reported a failure";
  }
  // The archived signals of a run, in the order of api::run_signal_names().
  auto& r = done.recording;
  r.trim();
  std::vector<storage::Signal> signals;
  signals.push_back({"aref", dt, std::move(r.aref)});
  signals.push_back({"a", dt, std::move(r.a)});
  signals.push_back({"err", dt, std::move(r.err)});
  signals.push_back({"x", dt, std::move(r.x)});
  signals.push_back({"dp", dt, std::move(r.dp)});
  signals.push_back({"ysp", dt, std::move(r.ysp)});
  signals.push_back({"u", dt, std::move(r.u)});
  archive_.runs().finish(id, rr, signals);
  return rr.status;
}

void ArchiveWriter::run_failed(std::int64_t id, const std::string& why, bool interrupted) {
  storage::RunResult rr;
  rr.status = interrupted ? storage::RunStatus::kInterrupted : storage::RunStatus::kFailed;
  if (interrupted) rr.abort_reason = "shutdown";
  rr.finished_at = now_rfc3339();
  rr.error = why;
  archive_.runs().finish(id, rr, {});
}

void ArchiveWriter::run_unplayed(std::int64_t id, Unplayed end, const std::string& why,
                                 const nlohmann::json& metrics) {
  storage::RunResult rr;
  rr.status = end == Unplayed::kInterrupted ? storage::RunStatus::kInterrupted
              : end == Unplayed::kAborted   ? storage::RunStatus::kAborted
                                            : storage::RunStatus::kFailed;
  rr.finished_at = now_rfc3339();
  rr.error = why;
  if (end == Unplayed::kInterrupted) rr.abort_reason = "shutdown";
  if (end == Unplayed::kAborted) {
    rr.abort_reason = rt::to_string(rt::TripReason::kOperator);
    rr.abort_detail = "aborted during a pre-run";
    rr.abort_time_s = 0.0;
  }
  rr.metrics = metrics.dump();
  archive_.runs().finish(id, rr, {});
}

}  // namespace shakelab::server::lab

#include "server/lab/views.hpp"

#include "api/run_outcome.hpp"

#include "api/problem.hpp"
#include "api/spec.hpp"
#include "server/lab/codec.hpp"
#include "server/lab/link_views.hpp"
#include "server/metrics/prometheus.hpp"

namespace shakelab::server::lab {
using nlohmann::json;

namespace {

api::JobRef job_ref(const JobTicket& t) { return api::JobRef{t.kind, t.id}; }

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

// A run's JSON straight from its archive record (its metrics are stored as the JSON
// api::to_json(jobs::RunMetrics) wrote).
json run_json(const storage::RunRecord& rec) {
  const std::string status(storage::to_string(rec.status));
  const bool finished =
      rec.status != storage::RunStatus::kQueued && rec.status != storage::RunStatus::kRunning;
  json request = json::parse(rec.request);
  json j = {{"id", rec.id},
            {"status", status},
            {"spec_id", rec.spec_id},
            {"identification_id", opt(rec.identification_id)},
            {"level_db", rec.level_db},
            {"created_at", rec.created_at},
            {"started_at", opt(rec.started_at)},
            {"finished_at", opt(rec.finished_at)},
            {"created_by", rec.created_by},
            {"parent_run_id", request.value("parent_run_id", json())},  // a pre-run's parent
            {"request", std::move(request)},
            {"progress", finished ? 1.0 : 0.0},
            {"metrics", rec.metrics ? json::parse(*rec.metrics) : json(nullptr)},
            {"abort_reason", opt(rec.abort_reason)},
            {"abort_detail", opt(rec.abort_detail)},
            {"abort_time_s", opt(rec.abort_time_s)},
            {"error", opt(rec.error)},
            {"table_name", rec.table_name},
            {"signals_deleted_at", opt(rec.signals_deleted_at)}};
  // A run that did not complete never passes, whatever an older record says (issue 12).
  if (finished && rec.status != storage::RunStatus::kCompleted && j["metrics"].is_object())
    api::never_passes(j["metrics"], status + (rec.abort_detail ? ": " + *rec.abort_detail
                                              : rec.error      ? ": " + *rec.error
                                                               : ""));
  return j;
}

// A spec's JSON straight from its archive record (the normalised document and reference
// summary it stored); listings leave out the bulky samples.
json spec_json(const storage::SpecRecord& rec, bool with_samples = true) {
  json doc = json::parse(rec.document);
  return {{"id", rec.id},
          {"status", "created"},
          {"name", rec.name},
          {"created_at", rec.created_at},
          {"created_by", rec.created_by},
          {"spec", with_samples ? std::move(doc) : api::strip_bulky(doc)},
          {"reference_summary", json::parse(rec.summary.empty() ? "null" : rec.summary)},
          {"table_name", rec.table_name}};
}

// An identification's JSON straight from its archive record; its results are the engine's
// HydraulicEstimate and IdentificationQuality as the archive stored them.
json identification_json(const storage::IdentificationRecord& rec,
                         const std::vector<storage::Approval>& approvals, double progress) {
  json approved = json::array();
  for (const auto& a : approvals)
    approved.push_back({{"approved_by", a.approved_by},
                        {"approved_at", a.approved_at},
                        {"superseded_at", opt(a.superseded_at)}});
  std::optional<sysid::HydraulicEstimate> h;
  if (rec.hydraulics) h = parse_hydraulics(*rec.hydraulics);
  json quality = nullptr;
  if (rec.quality)
    quality = api::identification_quality_json(parse_quality(*rec.quality), h ? &*h : nullptr);
  return {{"id", rec.id},
          {"status", std::string(storage::to_string(rec.status))},
          {"created_at", rec.created_at},
          {"started_at", opt(rec.started_at)},
          {"finished_at", opt(rec.finished_at)},
          {"created_by", rec.created_by},
          {"request", json::parse(rec.request)},
          {"progress", progress},
          {"approved", rec.approved},
          {"approvals", std::move(approved)},
          {"hydraulic_parameters", h ? api::to_json(*h) : json(nullptr)},
          {"quality", std::move(quality)},
          {"error", opt(rec.error)},
          {"table_name", rec.table_name}};
}

// A listing shows no live progress: a completed identification is 1, any other 0.
double stored_progress(const storage::IdentificationRecord& rec) {
  return rec.status == storage::IdentificationStatus::kCompleted ? 1.0 : 0.0;
}

}  // namespace

std::optional<api::JobRef> Views::current_job() const {
  const auto t = s_.scheduler.current_job();
  if (!t) return std::nullopt;
  return job_ref(*t);
}

json Views::table() const {
  const TableStatus st = s_.scheduler.status();
  api::TableView t;
  t.state = to_string(st.state);
  t.plant = s_.plant_kind;
  t.pace = s_.pace;
  if (st.job) t.current_job = api::CurrentJobView{job_ref(*st.job), st.progress, st.elapsed_s};
  t.approved_identification_id = s_.archive.identifications().approved_id();
  if (st.fault) t.fault = api::FaultView{st.fault->reason, st.fault->detail, st.fault->at};
  t.loop = s_.loop.stats().snapshot();
  json j = api::to_json(t);
  j["table_name"] = s_.archive.table_name();
  j["loop"]["telemetry_dropped"] = s_.loop.telemetry_dropped();
  if (s_.link != nullptr) j["loop"]["io"] = link_json(s_.link->link_figures());
  return j;
}

json Views::spec(std::int64_t id) const {
  auto rec = s_.archive.specs().get(id);
  if (!rec) throw api::not_found("spec " + std::to_string(id) + " does not exist");
  return spec_json(*rec);
}

json Views::specs(const api::Pagination& page, const storage::TableSelector& table) const {
  json items = json::array();
  for (const auto& rec :
       s_.archive.specs().list({page.limit, page.offset}, storage::SpecFields::kFull, table))
    items.push_back(spec_json(rec, false));
  return api::list_to_json(std::move(items), s_.archive.specs().count(table), page);
}

json Views::identification(std::int64_t id) const {
  auto rec = s_.archive.identifications().get(id);
  if (!rec) throw api::not_found("identification " + std::to_string(id) + " does not exist");
  const double progress = rec->status == storage::IdentificationStatus::kRunning
                              ? s_.scheduler.progress_of({rt::JobKind::kIdentification, id})
                              : stored_progress(*rec);
  return identification_json(*rec, s_.archive.identifications().approvals(id), progress);
}

json Views::identifications(const api::Pagination& page,
                            const storage::TableSelector& table) const {
  json items = json::array();
  for (const auto& rec : s_.archive.identifications().list({page.limit, page.offset}, table))
    items.push_back(identification_json(rec, s_.archive.identifications().approvals(rec.id),
                                        stored_progress(rec)));
  return api::list_to_json(std::move(items), s_.archive.identifications().count(table), page);
}

json Views::frf(std::int64_t id, int decimate) const {
  const auto r = s_.identifications.get(id);
  return api::frf_to_json(r->response, r->voltage_response, decimate);
}

json Views::run(std::int64_t id) const {
  auto rec = s_.archive.runs().get(id);
  if (!rec) throw api::not_found("run " + std::to_string(id) + " does not exist");
  json j = run_json(*rec);
  if (rec->status == storage::RunStatus::kRunning)
    j["progress"] = s_.scheduler.progress_of({rt::JobKind::kRun, id});
  return j;
}

json Views::runs(const api::Pagination& page, std::optional<std::int64_t> spec_id,
                 const storage::TableSelector& table) const {
  storage::RunFilter f;
  f.spec_id = spec_id;
  f.table = table;
  json items = json::array();
  for (const auto& rec : s_.archive.runs().list(f, {page.limit, page.offset}))
    items.push_back(run_json(rec));
  return api::list_to_json(std::move(items), s_.archive.runs().count(f), page);
}

api::SignalSet Views::run_signals(std::int64_t id, const std::vector<std::string>& names) const {
  auto rec = s_.archive.runs().get(id);
  if (!rec) throw api::not_found("run " + std::to_string(id) + " does not exist");
  if (rec->status == storage::RunStatus::kQueued || rec->status == storage::RunStatus::kRunning)
    throw api::conflict("run " + std::to_string(id) +
                        " has not finished; its signals are archived when it does");
  if (rec->signals_deleted_at) {
    throw api::ApiError(api::make_problem(410, "gone", "Gone",
                                          "the signals of run " + std::to_string(id) +
                                              " were deleted at " + *rec->signals_deleted_at +
                                              " (retention); its metrics remain"));
  }
  std::vector<std::string> want;
  for (const auto& n : names)
    if (n != "t") want.push_back(n);
  api::SignalSet set;
  set.dt_s = s_.dt_s;
  for (auto& s : s_.archive.runs().get_signals(id, want)) {
    set.dt_s = s.dt_s;
    set.signals.emplace_back(s.name, std::move(s.samples));
  }
  return set;
}

std::string Views::metrics_text() const {
  metrics::PrometheusText p;
  const auto s = s_.loop.stats().snapshot();
  p.counter("shakelab_loop_cycles_total", s.cycles, "Cycles executed by the real-time loop.");
  p.counter("shakelab_loop_overruns_total", s.overruns);
  p.gauge("shakelab_loop_longest_overrun_burst", s.longest_overrun_burst);
  p.counter("shakelab_loop_telemetry_dropped_total", s_.loop.telemetry_dropped());
  p.summary("shakelab_loop_compute_seconds", s.compute);
  p.summary("shakelab_loop_lateness_seconds", s.lateness);
  if (s_.link != nullptr) write_link_metrics(p, s_.link->link_figures());
  p.family("shakelab_table_state", "gauge");
  const auto st = s_.scheduler.state();
  for (const auto& n : kTableStateNames)
    p.sample("shakelab_table_state", {{"state", n.name}}, st == n.value ? 1 : 0);
  p.family("shakelab_jobs_total", "counter");
  for (const auto& [k, v] : s_.scheduler.job_counts())
    p.sample("shakelab_jobs_total",
             {{"type", rt::to_string(k.first)}, {"state", storage::to_string(k.second)}}, v);
  return p.str();
}

}  // namespace shakelab::server::lab

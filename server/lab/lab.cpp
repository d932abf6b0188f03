#include "server/lab/lab.hpp"

#include "api/engine_reference.hpp"
#include "api/identification_request.hpp"
#include "api/job_budget.hpp"
#include "api/json_body.hpp"
#include "api/problem.hpp"
#include "api/run_request.hpp"
#include "engine/jobs/job_memory.hpp"
#include "server/lab/link_views.hpp"
#include "server/lab/pre_runs.hpp"
#include "server/lab/settings.hpp"
#include "server/telemetry/hub.hpp"
#include "storage/errors.hpp"

namespace shakelab::server::lab {
using nlohmann::json;
using storage::now_rfc3339;

namespace {

std::string reference_kind(const api::SpecDocument& s) {
  if (!s.reference) return "";
  switch (s.reference->index()) {
    case 0:
      return "random";
    case 1:
      return "sine_sweep";
    default:
      return "record";
  }
}

}  // namespace

Lab::Lab(const Config& cfg, storage::Archive& archive, telemetry::Hub& hub, TableParts table)
    : cfg_(cfg),
      archive_(archive),
      hub_(hub),
      loop_(table.loop),
      plant_(table.plant),
      simulation_(table.simulation),
      plant_kind_(table.plant_kind),
      identifications_(archive),
      work_(cfg_, archive, identifications_, table.simulation, table.link),
      scheduler_(
          table.loop, [this](const JobTicket& t, JobControl& c) { return work_(t, c); },
          [this](const JobTicket& t, const std::string& why) { work_.fail(t, why); },
          [this] { pump_.request_state(); }),
      views_({archive, scheduler_, table.loop, identifications_, plant_kind(), cfg_.server.pace,
              cfg_.plant.dt_s, table.link}),
      predictor_(cfg_, archive, identifications_),
      pump_(
          table.loop, hub, [this] { return views_.current_job(); }, [this] { broadcast_state(); },
          [link = table.link](const rt::Trip& t) { return trip_text(t, link); }) {}

Lab::~Lab() { stop(); }

rt::RtPrivileges Lab::start() {
  const auto priv = loop_.start();
  scheduler_.start();
  pump_.start();
  return priv;
}

void Lab::stop() {
  scheduler_.stop();  // aborts the job on the loop and waits for the worker
  loop_.stop();
  pump_.stop();
}

void Lab::check_simulation_allowed(bool given) const {
  if (given && simulation_ == nullptr)
    throw api::conflict(std::string("the plant is ") + plant_kind() +
                        ": a \"simulation\" block (noise, seed) applies to the simulator only");
}

std::string Lab::state_message() const {
  return api::telemetry_state(to_string(scheduler_.state()), views_.current_job()).dump();
}

void Lab::broadcast_state() { hub_.broadcast(state_message()); }

// ------------------------------------------------------------------------------ commands

json Lab::create_spec(const json& body, const http::Caller& who) {
  const auto limits = spec_limits(cfg_);
  api::SpecDocument spec = api::parse_spec(body, limits);
  api::ReferenceSummary summary;
  const std::size_t budget = cfg_.server.job_memory_budget_bytes;
  const std::size_t samples = api::expected_reference_samples(spec, cfg_.plant.dt_s);
  if (spec.reference) {
    api::check_memory_budget(
        jobs::reference_memory(samples, api::run_shape(spec, 0).source_samples,
                               std::holds_alternative<api::RandomReference>(*spec.reference)),
        budget, "/reference", "building this reference");
    summary = api::reference_summary(spec, cfg_.plant.dt_s, limits);
    api::check_reference_physics(spec, summary, limits);
  }
  // A spec no run could ever play under the budget is refused now, not at its first run.
  api::check_memory_budget(
      jobs::run_memory(api::run_shape(spec, spec.reference ? summary.samples : samples),
                       cfg_.plant.dt_s, settle_cycles(cfg_)),
      budget, "/reference", "a run of this spec");
  storage::NewSpec ns;
  ns.name = spec.name;
  ns.created_at = now_rfc3339();
  ns.created_by = who.name;
  ns.reference_kind = reference_kind(spec);
  ns.controller_kind = api::to_string(spec.controller.config.kind);
  ns.document = api::to_json(spec).dump();
  ns.summary = spec.reference ? api::to_json(summary).dump() : "null";
  return views_.spec(archive_.specs().insert(ns));
}

void Lab::delete_spec(std::int64_t id) {
  const auto r = archive_.specs().remove(id);
  if (r == storage::DeleteResult::kNotFound)
    throw api::not_found("spec " + std::to_string(id) + " does not exist");
  if (r == storage::DeleteResult::kInUse)
    throw api::conflict("spec " + std::to_string(id) + " is used by a run and cannot be deleted");
}

json Lab::start_identification(const json& body, const http::Caller& who) {
  const auto req =
      api::parse_identification_request(body, cfg_.identification, identification_limits(cfg_));
  api::check_memory_budget(
      jobs::identification_memory(req.settings, cfg_.plant.dt_s, settle_cycles(cfg_)),
      cfg_.server.job_memory_budget_bytes, "/blocks",
      "this identification (" + std::to_string(req.settings.blocks) + " blocks of " +
          api::fmt_num(req.settings.block_duration_s) + " s)");
  check_simulation_allowed(req.simulation_given);
  auto slot = scheduler_.admit(rt::JobKind::kIdentification);
  const auto id =
      archive_.identifications().insert({api::to_json(req).dump(), now_rfc3339(), who.name});
  slot.commit(id);
  return views_.identification(id);
}

json Lab::approve(std::int64_t id, const http::Caller& who) {
  try {
    archive_.identifications().approve(id, who.name, now_rfc3339());
  } catch (const storage::NotFound&) {
    throw api::not_found("identification " + std::to_string(id) + " does not exist");
  } catch (const storage::Conflict& e) {
    throw api::conflict(e.what());
  }
  return views_.identification(id);
}

json Lab::start_run(const json& body, const http::Caller& who) {
  const auto rq = api::parse_run_request(body);
  const auto srec = archive_.specs().get(rq.spec_id);  // 404 for an unknown spec
  if (!srec) throw api::not_found("spec " + std::to_string(rq.spec_id) + " does not exist");
  const auto limits = spec_limits(cfg_);
  auto spec = api::parse_spec(json::parse(srec->document), limits);
  api::check_memory_budget(
      jobs::run_memory(api::run_shape(spec, api::expected_reference_samples(spec, cfg_.plant.dt_s)),
                       cfg_.plant.dt_s, settle_cycles(cfg_)),
      cfg_.server.job_memory_budget_bytes, "/spec_id", "a run of this spec");
  check_simulation_allowed(rq.simulation.has_value());
  if (rq.pace == rt::Pacing::kFast && !plant_.supports_fast_pacing())
    throw api::conflict(
        std::string("the plant is ") + plant_kind() +
        " in realtime sessions: a fast-paced run needs simulated time (the "
        "simulator, or an emulator in lockstep: start the server with --pace fast)");
  const bool needs_ident = spec.controller.config.kind != control::ControllerKind::kOpenLoop;
  if (rq.level_db && spec.reference) {
    // The run's own level: the reference (conditioned for the spec's level, as every run of
    // the spec plays it) must still fit the table there (422 at /level_db).
    const auto ref = api::built_reference(spec, cfg_.plant.dt_s, limits);
    const auto summary = api::reference_summary(spec, ref, *rq.level_db, cfg_.plant.dt_s);
    spec.level_db = *rq.level_db;
    api::check_reference_physics(spec, summary, limits);
  }
  spec.level_db = rq.level_db.value_or(spec.level_db);
  predictor_.refuse_infeasible(spec, rq.identification_id);  // 422 naming the quantity
  check_pre_runs(spec, rq);
  auto slot = scheduler_.admit(rt::JobKind::kRun);
  std::optional<std::int64_t> ident_id = rq.identification_id;
  if (!ident_id && needs_ident) {
    ident_id = archive_.identifications().approved_id();
    if (!ident_id)
      throw api::conflict(std::string("controller ") + api::to_string(spec.controller.config.kind) +
                          " needs an identification and none is approved; run "
                          "POST /api/v1/identifications, then approve it");
  }
  if (ident_id) {
    auto irec = archive_.identifications().get(*ident_id);
    if (!irec)
      throw api::not_found("identification " + std::to_string(*ident_id) + " does not exist");
    if (irec->status != storage::IdentificationStatus::kCompleted)
      throw api::conflict("identification " + std::to_string(*ident_id) + " is " +
                          std::string(storage::to_string(irec->status)) + ", not completed");
  }
  storage::NewRun nr;
  nr.spec_id = rq.spec_id;
  nr.identification_id = needs_ident ? ident_id : std::nullopt;
  nr.level_db = spec.level_db;  // the run's level (rq.level_db when given)
  nr.request = api::to_json(rq).dump();
  nr.created_at = now_rfc3339();
  nr.created_by = who.name;
  const auto id = archive_.runs().insert(nr);
  insert_pre_runs(archive_, nr, rq, id);
  slot.commit(id);
  return views_.run(id);
}

json Lab::abort_run(std::int64_t id) {
  auto rec = archive_.runs().get(id);
  if (!rec) throw api::not_found("run " + std::to_string(id) + " does not exist");
  if (!scheduler_.abort({rt::JobKind::kRun, id}))
    throw api::conflict("run " + std::to_string(id) + " is " +
                        std::string(storage::to_string(rec->status)) + ", nothing to abort");
  return views_.run(id);
}

json Lab::abort_identification(std::int64_t id) {
  auto rec = archive_.identifications().get(id);
  if (!rec) throw api::not_found("identification " + std::to_string(id) + " does not exist");
  if (!scheduler_.abort({rt::JobKind::kIdentification, id}))
    throw api::conflict("identification " + std::to_string(id) + " is " +
                        std::string(storage::to_string(rec->status)) + ", nothing to abort");
  return views_.identification(id);
}

json Lab::reset_table() {
  scheduler_.reset_fault();
  return views_.table();
}

}  // namespace shakelab::server::lab

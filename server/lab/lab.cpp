#include "server/lab/lab.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include <spdlog/spdlog.h>

#include "api/identification_request.hpp"
#include "api/problem.hpp"
#include "api/run_request.hpp"
#include "engine/control/classical.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/plant_setup.hpp"
#include "engine/sysid/identification.hpp"
#include "server/lab/codec.hpp"
#include "server/lab/reference_builder.hpp"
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

const char* trip_reason_name(rt::TripReason r) {
  switch (r) {
    case rt::TripReason::kStroke:
      return "stroke";
    case rt::TripReason::kVelocity:
      return "velocity";
    case rt::TripReason::kPressure:
      return "pressure";
    case rt::TripReason::kSaturation:
      return "saturation";
    case rt::TripReason::kRmsError:
      return "rms_error";
    case rt::TripReason::kSensor:
      return "sensor";
    case rt::TripReason::kDeadline:
      return "deadline";
    case rt::TripReason::kOperator:
      return "operator";
    default:
      return "none";
  }
}

std::string trip_detail(const rt::Trip& t) {
  std::ostringstream d;
  d << trip_reason_name(t.reason);
  if (t.channel != rt::SensorChannel::kNone) d << " (" << rt::to_string(t.channel) << ")";
  if (t.reason != rt::TripReason::kOperator) d << ": value " << t.value << ", limit " << t.limit;
  return d.str();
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

struct Lab::ActiveJob {};

Lab::Lab(const Config& cfg, storage::Archive& archive, telemetry::Hub& hub, TableParts table)
    : cfg_(cfg),
      archive_(archive),
      hub_(hub),
      loop_(&table.loop),
      plant_(table.plant),
      simulation_(table.simulation) {}

Lab::~Lab() { stop(); }

rt::RtPrivileges Lab::start() {
  const auto priv = loop_->start();
  worker_ = std::thread([this] { worker_main(); });
  pump_ = std::thread([this] { pump_main(); });
  return priv;
}

void Lab::stop() {
  {
    std::lock_guard lk(mu_);
    if (stopping_) return;
    stopping_ = true;
    abort_requested_ = true;
  }
  cv_.notify_all();
  if (loop_) loop_->abort();
  if (worker_.joinable()) worker_.join();
  if (loop_) loop_->stop();
  pump_stop_ = true;
  if (pump_.joinable()) pump_.join();
}

// ------------------------------------------------------------------------------ helpers

api::SpecLimits Lab::spec_limits() const {
  api::SpecLimits l;
  l.dt_s = cfg_.plant.dt_s;
  l.valve_limit_v = cfg_.plant.hydraulic.valve_input_limit_v;
  l.stroke_limit_m = cfg_.interlocks.stroke_limit_m;
  l.velocity_limit_m_s = cfg_.interlocks.velocity_limit_m_s;
  l.default_variant = cfg_.controller.variant;
  l.default_tvc_gains = cfg_.controller.tvc_gains;
  l.default_velocity_crossover_hz = cfg_.controller.velocity_crossover_hz;
  return l;
}

rt::InterlockLimits Lab::interlock_limits() const {
  const auto& c = cfg_.interlocks;
  rt::InterlockLimits l;
  l.stroke_limit_m = c.stroke_limit_m;
  l.velocity_limit_m_s = c.velocity_limit_m_s;
  l.pressure_min_pa = c.pressure_min_pa;
  l.pressure_max_pa = c.pressure_max_pa;
  l.valve_limit_v = cfg_.plant.hydraulic.valve_input_limit_v;
  l.saturation_time_s = c.saturation_time_s;
  l.rms_window_s = c.rms_window_s;
  l.frozen_cycles = c.frozen_cycles;
  l.deadline_miss_cycles = c.deadline_miss_cycles;
  l.abort_fade_s = c.abort_fade_s;
  return l;
}

void Lab::check_table_free_locked() const {
  if (stopping_) throw api::conflict("the server is shutting down");
  if (fault_ || loop_->state() == rt::LoopState::kFault)
    throw api::conflict(
        "the table is in fault" +
        (fault_ ? " (" + fault_->reason + ": " + fault_->detail + ")" : std::string()) +
        "; clear it with POST /api/v1/table/reset");
  if (current_ || !queue_.empty()) {
    const auto& j = current_ ? *current_ : queue_.front();
    throw api::conflict("the table is busy with " + j.type + " " + std::to_string(j.id));
  }
}

void Lab::check_simulation_allowed(bool given) const {
  if (given && simulation_ == nullptr)
    throw api::conflict(std::string("the plant is ") + plant_kind() +
                        ": a \"simulation\" block (noise, seed) applies to the simulator only");
}

std::function<void(io::Plant&)> Lab::job_setup(
    const std::optional<api::SimulationOptions>& sim) const {
  return jobs::start_from_rest(simulation_, {sim && sim->noise, sim ? sim->seed : 1});
}

void Lab::count_job(const std::string& type, const std::string& status) {
  std::lock_guard lk(mu_);
  counters_.jobs_by_state[type + "|" + status]++;
}

api::SpecDocument Lab::load_spec(std::int64_t id) const {
  auto rec = archive_.specs().get(id);
  if (!rec) throw api::not_found("spec " + std::to_string(id) + " does not exist");
  return api::parse_spec(json::parse(rec->document), spec_limits());
}

std::shared_ptr<const sysid::IdentificationResult> Lab::load_identification(std::int64_t id) const {
  {
    std::lock_guard lk(mu_);
    auto it = ident_cache_.find(id);
    if (it != ident_cache_.end()) return it->second;
  }
  auto rec = archive_.identifications().get(id);
  if (!rec) throw api::not_found("identification " + std::to_string(id) + " does not exist");
  if (rec->status != storage::IdentificationStatus::kCompleted)
    throw api::conflict("identification " + std::to_string(id) + " is " +
                        std::string(storage::to_string(rec->status)) + ", not completed");
  auto r = std::make_shared<sysid::IdentificationResult>();
  r->hydraulics = parse_hydraulics(rec->hydraulics.value_or("{}"));
  r->quality = parse_quality(rec->quality.value_or("{}"));
  from_spectra(archive_.identifications().get_spectra(id), *r);
  std::lock_guard lk(mu_);
  ident_cache_[id] = r;
  return r;
}

// ------------------------------------------------------------------------------ commands

json Lab::create_spec(const json& body, const http::Caller& who) {
  const auto limits = spec_limits();
  api::SpecDocument spec = api::parse_spec(body, limits);
  api::ReferenceSummary summary;
  if (spec.reference) {
    const auto ref = build_reference(spec, cfg_.plant.dt_s);
    summary = summarize(spec, ref, cfg_.plant.dt_s);
    api::check_reference_physics(spec, summary, limits);
  }
  storage::NewSpec ns;
  ns.name = spec.name;
  ns.created_at = now_rfc3339();
  ns.created_by = who.name;
  ns.reference_kind = reference_kind(spec);
  ns.controller_kind = api::to_string(spec.controller.config.kind);
  ns.document = api::to_json(spec).dump();
  ns.summary = spec.reference ? api::to_json(summary).dump() : "null";
  const auto id = archive_.specs().insert(ns);
  return spec_json(id);
}

void Lab::delete_spec(std::int64_t id) {
  const auto r = archive_.specs().remove(id);
  if (r == storage::DeleteResult::kNotFound)
    throw api::not_found("spec " + std::to_string(id) + " does not exist");
  if (r == storage::DeleteResult::kInUse) {
    throw api::conflict("spec " + std::to_string(id) + " is used by a run and cannot be deleted");
  }
}

json Lab::start_identification(const json& body, const http::Caller& who) {
  api::IdentificationLimits il;
  il.dt_s = cfg_.plant.dt_s;
  const auto req = api::parse_identification_request(body, cfg_.identification, il);
  check_simulation_allowed(req.simulation_given);
  std::int64_t id = 0;
  {
    std::lock_guard lk(mu_);
    check_table_free_locked();
    id = archive_.identifications().insert({api::to_json(req).dump(), now_rfc3339(), who.name});
    queue_.push_back({"identification", id});
    abort_requested_ = false;
  }
  cv_.notify_all();
  broadcast_state();
  return identification_json(id);
}

json Lab::approve(std::int64_t id, const http::Caller& who) {
  try {
    archive_.identifications().approve(id, who.name, now_rfc3339());
  } catch (const storage::NotFound&) {
    throw api::not_found("identification " + std::to_string(id) + " does not exist");
  } catch (const storage::Conflict& e) {
    throw api::conflict("only a completed identification can be approved: " +
                        std::string(e.what()));
  }
  return identification_json(id);
}

json Lab::start_run(const json& body, const http::Caller& who) {
  const auto rq = api::parse_run_request(body);
  const auto spec = load_spec(rq.spec_id);  // 404 for an unknown spec
  check_simulation_allowed(rq.simulation.has_value());
  const bool needs_ident = spec.controller.config.kind != control::ControllerKind::kOpenLoop;
  std::int64_t id = 0;
  {
    std::lock_guard lk(mu_);
    {
      check_table_free_locked();
      std::optional<std::int64_t> ident_id = rq.identification_id;
      if (!ident_id && needs_ident) {
        ident_id = archive_.identifications().approved_id();
        if (!ident_id)
          throw api::conflict(std::string("controller ") +
                              api::to_string(spec.controller.config.kind) +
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
      nr.level_db = spec.level_db;
      nr.request = api::to_json(rq).dump();
      nr.created_at = now_rfc3339();
      nr.created_by = who.name;
      id = archive_.runs().insert(nr);
      queue_.push_back({"run", id});
      abort_requested_ = false;
    }
  }
  cv_.notify_all();
  broadcast_state();
  return run_json(id);
}

json Lab::abort_run(std::int64_t id) {
  auto rec = archive_.runs().get(id);
  if (!rec) throw api::not_found("run " + std::to_string(id) + " does not exist");
  {
    std::lock_guard lk(mu_);
    const bool ours = (current_ && current_->type == "run" && current_->id == id) ||
                      (!queue_.empty() && queue_.front().type == "run" && queue_.front().id == id);
    if (!ours) {
      throw api::conflict("run " + std::to_string(id) + " is " +
                          std::string(storage::to_string(rec->status)) + ", nothing to abort");
    }
    abort_requested_ = true;
  }
  loop_->abort();
  return run_json(id);
}

json Lab::reset_table() {
  {
    std::lock_guard lk(mu_);
    if (!fault_ && loop_->state() != rt::LoopState::kFault) {
      throw api::conflict("the table is not in fault");
    }
    if (current_) throw api::conflict("a job is still settling; try again in a moment");
    fault_.reset();
  }
  loop_->reset_fault();
  for (int i = 0; i < 500 && loop_->state() == rt::LoopState::kFault; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  broadcast_state();
  return table_json();
}

// ------------------------------------------------------------------------------ worker

void Lab::worker_main() {
  for (;;) {
    Pending p;
    {
      std::unique_lock lk(mu_);
      cv_.wait(lk, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      p = queue_.front();
      queue_.pop_front();
      current_ = p;
    }
    broadcast_state();
    try {
      if (p.type == "identification")
        run_identification(p.id);
      else
        run_test(p.id);
    } catch (const std::exception& e) {
      spdlog::error("{} {} failed: {}", p.type, p.id, e.what());
      try {
        if (p.type == "identification") {
          archive_.identifications().fail(p.id, now_rfc3339(), e.what());
        } else {
          storage::RunResult rr;
          rr.status = storage::RunStatus::kFailed;
          rr.finished_at = now_rfc3339();
          rr.error = e.what();
          archive_.runs().finish(p.id, rr, {});
        }
      } catch (const std::exception& e2) {
        spdlog::error("archiving the failure of {} {} failed: {}", p.type, p.id, e2.what());
      }
      count_job(p.type, "failed");
    }
    {
      std::lock_guard lk(mu_);
      current_.reset();
      progress_base_ = 0.0;
      progress_span_ = 1.0;
    }
    broadcast_state();
  }
}

double Lab::progress_of(std::int64_t id) const {
  std::lock_guard lk(mu_);
  if (!current_ || current_->id != id) return 0.0;
  const bool on_loop = loop_->current_job_id() == static_cast<std::uint64_t>(id);
  return progress_base_ + progress_span_ * (on_loop ? loop_->progress() : 0.0);
}

std::unique_ptr<rt::Job> Lab::execute(std::unique_ptr<rt::Job> job) {
  while (!loop_->submit(job)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  bool abort_sent = false;
  for (;;) {
    if (auto done = loop_->take_finished()) {
      if (done->status == rt::JobStatus::kRefused) return nullptr;
      std::lock_guard lk(mu_);
      progress_base_ += progress_span_;  // this pass is done; archiving follows
      return done;
    }
    {
      std::lock_guard lk(mu_);
      if (abort_requested_ && !abort_sent) {
        loop_->abort();
        abort_sent = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void Lab::run_identification(std::int64_t id) {
  auto rec = archive_.identifications().get(id);
  if (!rec) return;
  const auto req = api::parse_identification_request(json::parse(rec->request), cfg_.identification,
                                                     api::IdentificationLimits{cfg_.plant.dt_s});
  archive_.identifications().mark_running(id, now_rfc3339());
  const auto known = jobs::KnownPlant::from(cfg_.plant);
  auto job = jobs::build_identification_job(req.settings, known, interlock_limits(),
                                            static_cast<std::uint64_t>(id));
  job->on_start = job_setup(req.simulation);
  auto done = execute(std::move(job));
  if (!done) throw std::runtime_error("the loop refused the identification (busy or in fault)");
  if (done->status != rt::JobStatus::kCompleted) {
    record_fault(*done);
    throw std::runtime_error("identification stopped: " + trip_detail(done->abort.trip));
  }
  // Post-processing runs here, off the loop.
  const auto record = jobs::identification_record(*done, req.settings);
  done.reset();
  auto result = std::make_shared<sysid::IdentificationResult>(
      sysid::identify_from_record(record, req.settings, cfg_.plant));
  storage::IdentificationResult ir;
  ir.finished_at = now_rfc3339();
  ir.hydraulics = hydraulics_document(result->hydraulics);
  ir.quality = quality_document(result->quality);
  ir.spectra = to_spectra(*result);
  archive_.identifications().complete(id, ir);
  {
    std::lock_guard lk(mu_);
    ident_cache_[id] = result;
  }
  count_job("identification", "completed");
  spdlog::info("identification {} completed: min coherence {:.3f} in {}-{} Hz", id,
               result->quality.min_coherence_in_band, result->quality.band_lo_hz,
               result->quality.band_hi_hz);
}

void Lab::record_fault(const rt::Job& job) {
  if (job.status != rt::JobStatus::kAborted) return;
  if (job.abort.trip.reason == rt::TripReason::kOperator) return;
  std::lock_guard lk(mu_);
  fault_ = api::FaultView{trip_reason_name(job.abort.trip.reason), trip_detail(job.abort.trip),
                          now_rfc3339()};
}

void Lab::run_test(std::int64_t id) {
  auto rec = archive_.runs().get(id);
  if (!rec) return;
  const auto spec = load_spec(rec->spec_id);
  const auto rq = api::parse_run_request(json::parse(rec->request));
  std::shared_ptr<const sysid::IdentificationResult> ident;
  if (rec->identification_id) ident = load_identification(*rec->identification_id);
  {
    std::lock_guard lk(mu_);
    if (abort_requested_) {
      storage::RunResult rr;
      rr.status = storage::RunStatus::kAborted;
      rr.finished_at = now_rfc3339();
      rr.abort_reason = "operator";
      rr.abort_detail = "aborted before it started";
      rr.abort_time_s = 0.0;
      archive_.runs().finish(id, rr, {});
      count_job("run", "aborted");
      return;
    }
  }
  archive_.runs().mark_running(id, now_rfc3339());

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
  in.limits = interlock_limits();
  in.limits.rms_abort_m_s2 = spec.acceptance.abort_accel_error_rms_m_s2.value_or(0.0);
  if (spec.controller.config.kind == control::ControllerKind::kOpenLoop) {
    in.drive_v = drive_at(spec.controller.drive, dt);
    in.fade_in_s = in.fade_out_s = 0.0;  // a drive file is played as is
  }
  const auto known = jobs::KnownPlant::from(cfg_.plant);
  const int iterations = spec.controller.config.kind == control::ControllerKind::kClassical
                             ? std::max(1, spec.controller.config.classical_iterations)
                             : 1;
  std::unique_ptr<rt::Job> done;
  json iteration_log = json::array();
  {
    std::lock_guard lk(mu_);
    progress_span_ = 1.0 / iterations;
  }
  for (int it = 0; it < iterations; ++it) {
    auto job = jobs::build_run_job(in, known, ident.get(), static_cast<std::uint64_t>(id));
    job->on_start = job_setup(rq.simulation);
    if (rq.pace)
      job->pacing = *rq.pace == api::Pace::kRealtime ? rt::Pacing::kRealtime : rt::Pacing::kFast;
    done = execute(std::move(job));
    if (!done) throw std::runtime_error("the loop refused the run (busy or in fault)");
    const auto m = jobs::run_metrics(*done, dt);
    iteration_log.push_back({{"iteration", it + 1},
                             {"accel_error_rms_m_s2", m.accel_error_rms_m_s2},
                             {"status", rt::to_string(done->status)}});
    if (done->status != rt::JobStatus::kCompleted || it + 1 == iterations) break;
    {
      std::lock_guard lk(mu_);
      if (abort_requested_) break;
    }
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
  auto mv = to_view(m, spec);
  json metrics = api::to_json(mv);
  if (iterations > 1) metrics["iterations"] = iteration_log;
  storage::RunResult rr;
  rr.finished_at = now_rfc3339();
  rr.metrics = metrics.dump();
  switch (done->status) {
    case rt::JobStatus::kCompleted:
      rr.status = storage::RunStatus::kCompleted;
      break;
    case rt::JobStatus::kAborted:
      rr.status = storage::RunStatus::kAborted;
      rr.abort_reason = trip_reason_name(done->abort.trip.reason);
      rr.abort_detail = trip_detail(done->abort.trip);
      rr.abort_time_s = static_cast<double>(done->abort.at_sample) * dt;
      break;
    default:
      rr.status = storage::RunStatus::kFailed;
      rr.error = "the loop reported a failure";
  }
  record_fault(*done);
  auto& r = done->recording;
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
  count_job("run", std::string(storage::to_string(rr.status)));
  spdlog::info("run {} {}: rms error {:.4f} m/s^2 over {:.2f} s", id, storage::to_string(rr.status),
               m.accel_error_rms_m_s2, m.duration_s);
}

// ------------------------------------------------------------------------------ pump

void Lab::pump_main() {
  std::vector<rt::TelemetrySample> buf(4096);
  std::vector<telemetry::Sample> out;
  out.reserve(buf.size());
  rt::LoopState last_state = loop_->state();
  while (!pump_stop_) {
    bool any = false;
    for (;;) {
      const std::size_t n = loop_->telemetry().pop_bulk(buf.data(), buf.size());
      if (n == 0) break;
      any = true;
      std::string type = "run";
      {
        std::lock_guard lk(mu_);
        if (current_) type = current_->type;
      }
      std::size_t i = 0;
      while (i < n) {
        // Frames never mix jobs: cut at every change of job id.
        const auto job = buf[i].job_id;
        out.clear();
        for (; i < n && buf[i].job_id == job; ++i) {
          const auto& s = buf[i];
          out.push_back({s.t_s, s.aref_m_s2, s.a_m_s2, s.err_m_s2, s.x_m, s.dp_n_s, s.ysp_m, s.u_v,
                         s.rms_err_m_s2});
        }
        hub_.push(out.data(), out.size(), job ? type : std::string(), static_cast<long long>(job));
      }
    }
    rt::LoopEvent ev;
    while (loop_->events().try_pop(ev)) {
      any = true;
      api::TelemetryEventView v;
      v.t_s = ev.t_s;
      std::string type;
      {
        std::lock_guard lk(mu_);
        type = current_ ? current_->type : "run";
      }
      if (ev.job_id) v.job = api::JobRef{type, static_cast<std::int64_t>(ev.job_id)};
      switch (ev.type) {
        case rt::LoopEventType::kJobStarted:
          v.event = "job_started";
          break;
        case rt::LoopEventType::kJobFinished:
          hub_.flush();
          v.event = "job_finished";
          v.detail = rt::to_string(ev.status);
          break;
        case rt::LoopEventType::kInterlockTrip: {
          v.event = "interlock_trip";
          v.reason = trip_reason_name(ev.reason);
          rt::Trip t{ev.reason, ev.value, ev.limit, ev.channel};
          v.detail = trip_detail(t);
          break;
        }
        case rt::LoopEventType::kFaultCleared:
          v.event = "fault_cleared";
          break;
        default:
          continue;
      }
      hub_.broadcast(api::telemetry_event(v).dump());
    }
    const auto st = loop_->state();
    if (st != last_state) {
      last_state = st;
      broadcast_state();
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void Lab::broadcast_state() {
  hub_.broadcast(api::telemetry_state(state_name(), current_job()).dump());
}

// ------------------------------------------------------------------------------ views

std::string Lab::state_name() const {
  std::lock_guard lk(mu_);
  if (fault_ || loop_->state() == rt::LoopState::kFault) return "fault";
  const auto* j = current_ ? &*current_ : (queue_.empty() ? nullptr : &queue_.front());
  if (!j) return "idle";
  return j->type == "identification" ? "identifying" : "running";
}

std::optional<api::JobRef> Lab::current_job() const {
  std::lock_guard lk(mu_);
  const auto* j = current_ ? &*current_ : (queue_.empty() ? nullptr : &queue_.front());
  if (!j) return std::nullopt;
  return api::JobRef{j->type, j->id};
}

json Lab::table_json() const {
  api::TableView t;
  t.state = state_name();
  t.plant = plant_kind();
  t.pace = cfg_.server.pace;
  if (auto j = current_job()) {
    api::CurrentJobView c;
    c.job = *j;
    c.progress = std::min(1.0, progress_of(j->id));
    c.elapsed_s =
        loop_->current_job_id() == static_cast<std::uint64_t>(j->id) ? loop_->plant_time_s() : 0.0;
    t.current_job = c;
  }
  t.approved_identification_id = archive_.identifications().approved_id();
  {
    std::lock_guard lk(mu_);
    t.fault = fault_;
    if (!fault_ && loop_->state() == rt::LoopState::kFault)
      t.fault = api::FaultView{"unknown", "the loop is in fault", ""};
  }
  const auto s = loop_->stats().snapshot();
  api::LoopFiguresView lf;
  lf.cycles = s.cycles;
  lf.compute_us_p50 = s.compute.p50_s * 1e6;
  lf.compute_us_p99 = s.compute.p99_s * 1e6;
  lf.compute_us_p999 = s.compute.p999_s * 1e6;
  lf.compute_us_max = s.compute.max_s * 1e6;
  lf.lateness_us_p50 = s.lateness.p50_s * 1e6;
  lf.lateness_us_p99 = s.lateness.p99_s * 1e6;
  lf.lateness_us_p999 = s.lateness.p999_s * 1e6;
  lf.lateness_us_max = s.lateness.max_s * 1e6;
  lf.overruns = s.overruns;
  lf.longest_overrun_burst = s.longest_overrun_burst;
  t.loop = lf;
  json j = api::to_json(t);
  j["loop"]["paced_cycles"] = s.paced_cycles;
  j["loop"]["telemetry_dropped"] = loop_->telemetry_dropped();
  return j;
}

json Lab::spec_json(std::int64_t id) const {
  auto rec = archive_.specs().get(id);
  if (!rec) throw api::not_found("spec " + std::to_string(id) + " does not exist");
  api::SpecView v{rec->id,
                  rec->name,
                  rec->created_at,
                  rec->created_by,
                  json::parse(rec->document),
                  json::parse(rec->summary.empty() ? "null" : rec->summary)};
  return api::to_json(v);
}

json Lab::specs_json(const api::Pagination& page) const {
  json items = json::array();
  for (const auto& rec :
       archive_.specs().list({page.limit, page.offset}, storage::SpecFields::kFull)) {
    api::SpecView v{rec.id,
                    rec.name,
                    rec.created_at,
                    rec.created_by,
                    json::parse(rec.document),
                    json::parse(rec.summary.empty() ? "null" : rec.summary)};
    items.push_back(api::to_json(v, false));
  }
  return api::list_to_json(std::move(items), archive_.specs().count(), page);
}

namespace {
api::IdentificationView ident_view(const storage::IdentificationRecord& rec,
                                   const std::vector<storage::Approval>& approvals) {
  api::IdentificationView v;
  v.id = rec.id;
  v.status = std::string(storage::to_string(rec.status));
  v.created_at = rec.created_at;
  v.started_at = rec.started_at;
  v.finished_at = rec.finished_at;
  v.created_by = rec.created_by;
  v.request = json::parse(rec.request);
  v.approved = rec.approved;
  for (const auto& a : approvals)
    v.approvals.push_back({a.approved_by, a.approved_at, a.superseded_at});
  if (rec.hydraulics) v.hydraulics = parse_hydraulics(*rec.hydraulics);
  if (rec.quality) v.quality = parse_quality(*rec.quality);
  v.error = rec.error;
  v.progress = rec.status == storage::IdentificationStatus::kCompleted ? 1.0 : 0.0;
  return v;
}

api::RunView run_view(const storage::RunRecord& rec) {
  api::RunView v;
  v.id = rec.id;
  v.status = std::string(storage::to_string(rec.status));
  v.spec_id = rec.spec_id;
  v.identification_id = rec.identification_id;
  v.level_db = rec.level_db;
  v.created_at = rec.created_at;
  v.started_at = rec.started_at;
  v.finished_at = rec.finished_at;
  v.created_by = rec.created_by;
  v.request = json::parse(rec.request);
  v.abort_reason = rec.abort_reason;
  v.abort_detail = rec.abort_detail;
  v.abort_time_s = rec.abort_time_s;
  v.error = rec.error;
  const bool finished =
      rec.status != storage::RunStatus::kQueued && rec.status != storage::RunStatus::kRunning;
  v.progress = finished ? 1.0 : 0.0;
  return v;
}
}  // namespace

json Lab::identification_json(std::int64_t id) const {
  auto rec = archive_.identifications().get(id);
  if (!rec) throw api::not_found("identification " + std::to_string(id) + " does not exist");
  auto v = ident_view(*rec, archive_.identifications().approvals(id));
  if (rec->status == storage::IdentificationStatus::kRunning)
    v.progress = std::min(1.0, progress_of(id));
  return api::to_json(v);
}

json Lab::identifications_json(const api::Pagination& page) const {
  json items = json::array();
  for (const auto& rec : archive_.identifications().list({page.limit, page.offset}))
    items.push_back(api::to_json(ident_view(rec, archive_.identifications().approvals(rec.id))));
  return api::list_to_json(std::move(items), archive_.identifications().count(), page);
}

json Lab::frf_json(std::int64_t id, int decimate) const {
  auto r = load_identification(id);
  return api::frf_to_json(r->response, r->voltage_response, decimate);
}

json Lab::run_json(std::int64_t id) const {
  auto rec = archive_.runs().get(id);
  if (!rec) throw api::not_found("run " + std::to_string(id) + " does not exist");
  auto v = run_view(*rec);
  json j = api::to_json(v);
  if (rec->metrics) j["metrics"] = json::parse(*rec->metrics);
  if (rec->status == storage::RunStatus::kRunning) j["progress"] = std::min(1.0, progress_of(id));
  return j;
}

json Lab::runs_json(const api::Pagination& page, std::optional<std::int64_t> spec_id) const {
  storage::RunFilter f;
  f.spec_id = spec_id;
  json items = json::array();
  for (const auto& rec : archive_.runs().list(f, {page.limit, page.offset})) {
    json j = api::to_json(run_view(rec));
    if (rec.metrics) j["metrics"] = json::parse(*rec.metrics);
    items.push_back(std::move(j));
  }
  return api::list_to_json(std::move(items), archive_.runs().count(f), page);
}

api::SignalSet Lab::run_signals(std::int64_t id, const std::vector<std::string>& names) const {
  auto rec = archive_.runs().get(id);
  if (!rec) throw api::not_found("run " + std::to_string(id) + " does not exist");
  if (rec->status == storage::RunStatus::kQueued || rec->status == storage::RunStatus::kRunning)
    throw api::conflict("run " + std::to_string(id) +
                        " has not finished; its signals are archived when it does");
  std::vector<std::string> want;
  for (const auto& n : names)
    if (n != "t") want.push_back(n);
  api::SignalSet set;
  set.dt_s = cfg_.plant.dt_s;
  for (auto& s : archive_.runs().get_signals(id, want)) {
    set.dt_s = s.dt_s;
    set.signals.emplace_back(s.name, std::move(s.samples));
  }
  return set;
}

std::string Lab::metrics_text() const {
  std::ostringstream o;
  const auto s = loop_->stats().snapshot();
  o << "# HELP shakelab_loop_cycles_total Cycles executed by the real-time loop.\n"
    << "# TYPE shakelab_loop_cycles_total counter\n"
    << "shakelab_loop_cycles_total " << s.cycles << "\n"
    << "# TYPE shakelab_loop_overruns_total counter\n"
    << "shakelab_loop_overruns_total " << s.overruns << "\n"
    << "# TYPE shakelab_loop_longest_overrun_burst gauge\n"
    << "shakelab_loop_longest_overrun_burst " << s.longest_overrun_burst << "\n"
    << "# TYPE shakelab_loop_telemetry_dropped_total counter\n"
    << "shakelab_loop_telemetry_dropped_total " << loop_->telemetry_dropped() << "\n";
  auto q = [&](const char* name, const rt::LatencySummary& l) {
    o << "# TYPE " << name << " summary\n";
    o << name << "{quantile=\"0.5\"} " << l.p50_s << "\n";
    o << name << "{quantile=\"0.99\"} " << l.p99_s << "\n";
    o << name << "{quantile=\"0.999\"} " << l.p999_s << "\n";
    o << name << "{quantile=\"1\"} " << l.max_s << "\n";
    o << name << "_count " << l.count << "\n";
  };
  q("shakelab_loop_compute_seconds", s.compute);
  q("shakelab_loop_lateness_seconds", s.lateness);
  o << "# TYPE shakelab_table_state gauge\n";
  const auto st = state_name();
  for (const char* n : {"idle", "identifying", "running", "fault"})
    o << "shakelab_table_state{state=\"" << n << "\"} " << (st == n ? 1 : 0) << "\n";
  o << "# TYPE shakelab_jobs_total counter\n";
  std::lock_guard lk(mu_);
  for (const auto& [k, v] : counters_.jobs_by_state) {
    const auto bar = k.find('|');
    o << "shakelab_jobs_total{type=\"" << k.substr(0, bar) << "\",state=\"" << k.substr(bar + 1)
      << "\"} " << v << "\n";
  }
  return o.str();
}

}  // namespace shakelab::server::lab

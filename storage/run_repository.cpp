#include "storage/run_repository.hpp"

#include <cmath>
#include <stdexcept>

#include "storage/blob.hpp"
#include "storage/errors.hpp"

namespace shakelab::storage {

namespace {

constexpr const char* kSelect =
    "SELECT id, spec_id, identification_id, status, level_db, request, created_at, started_at, "
    "finished_at, created_by, metrics, abort_reason, abort_detail, abort_time_s, error "
    "FROM runs ";

// Filters are bound as (?1 IS NULL OR column = ?1) so one cached statement serves all of them.
constexpr const char* kWhere =
    "WHERE (?1 IS NULL OR spec_id = ?1) AND (?2 IS NULL OR status = ?2) ";

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.id = s.column_int64(0);
  r.spec_id = s.column_int64(1);
  r.identification_id = s.column_optional_int64(2);
  r.status = parse_run_status(s.column_text(3));
  r.level_db = s.column_double(4);
  r.request = s.column_text(5);
  r.created_at = s.column_text(6);
  r.started_at = s.column_optional_text(7);
  r.finished_at = s.column_optional_text(8);
  r.created_by = s.column_text(9);
  r.metrics = s.column_optional_text(10);
  r.abort_reason = s.column_optional_text(11);
  r.abort_detail = s.column_optional_text(12);
  r.abort_time_s = s.column_optional_double(13);
  r.error = s.column_optional_text(14);
  return r;
}

void bind_filter(Statement& s, const RunFilter& f) {
  s.bind(1, f.spec_id);
  if (f.status) {
    s.bind(2, to_string(*f.status));
  } else {
    s.bind_null(2);
  }
}

std::string run_text(std::int64_t id) { return "run " + std::to_string(id); }

}  // namespace

RunStatus RunRepository::status_of(std::int64_t id) {
  auto s = db_.prepare("SELECT status FROM runs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) throw NotFound(run_text(id) + " does not exist");
  return parse_run_status(s.column_text(0));
}

std::int64_t RunRepository::insert(const NewRun& run) {
  if (!std::isfinite(run.level_db)) {
    throw std::invalid_argument("run level_db = " + std::to_string(run.level_db) +
                                " is not finite");
  }
  Transaction t(db_);
  // Checked explicitly for a NotFound naming the id; the foreign keys remain the guarantee.
  {
    auto s = db_.prepare("SELECT 1 FROM specs WHERE id = ?");
    s.bind(1, run.spec_id);
    if (!s.step()) throw NotFound("spec " + std::to_string(run.spec_id) + " does not exist");
  }
  if (run.identification_id) {
    auto s = db_.prepare("SELECT 1 FROM identifications WHERE id = ?");
    s.bind(1, *run.identification_id);
    if (!s.step()) {
      throw NotFound("identification " + std::to_string(*run.identification_id) +
                     " does not exist");
    }
  }
  auto s = db_.prepare(
      "INSERT INTO runs (spec_id, identification_id, status, level_db, request, created_at, "
      "created_by) VALUES (?, ?, 'queued', ?, ?, ?, ?)");
  s.bind(1, run.spec_id)
      .bind(2, run.identification_id)
      .bind(3, run.level_db)
      .bind(4, run.request)
      .bind(5, run.created_at)
      .bind(6, run.created_by)
      .run();
  const auto id = db_.last_insert_rowid();
  t.commit();
  return id;
}

void RunRepository::mark_running(std::int64_t id, const std::string& started_at) {
  Transaction t(db_);
  const auto status = status_of(id);
  if (status != RunStatus::kQueued) {
    throw Conflict(run_text(id) + " is " + std::string(to_string(status)) + ", not queued");
  }
  auto s = db_.prepare("UPDATE runs SET status = 'running', started_at = ? WHERE id = ?");
  s.bind(1, started_at).bind(2, id).run();
  t.commit();
}

void RunRepository::finish(std::int64_t id, const RunResult& result,
                           std::span<const Signal> signals) {
  if (result.status != RunStatus::kCompleted && result.status != RunStatus::kAborted &&
      result.status != RunStatus::kFailed) {
    throw std::invalid_argument("run " + std::to_string(id) + " cannot finish as '" +
                                std::string(to_string(result.status)) +
                                "' (completed, aborted or failed)");
  }
  for (const Signal& sig : signals) {
    if (sig.name.empty()) throw std::invalid_argument("signal name must not be empty");
    if (!std::isfinite(sig.dt_s) || sig.dt_s <= 0.0) {
      throw std::invalid_argument("signal '" + sig.name + "' dt_s = " + std::to_string(sig.dt_s) +
                                  " must be finite and > 0");
    }
  }
  Transaction t(db_);
  const auto status = status_of(id);
  if (status != RunStatus::kQueued && status != RunStatus::kRunning) {
    throw Conflict(run_text(id) + " is " + std::string(to_string(status)) +
                   ", only a queued or running run can finish");
  }
  {
    auto s = db_.prepare(
        "UPDATE runs SET status = ?, finished_at = ?, metrics = ?, abort_reason = ?, "
        "abort_detail = ?, abort_time_s = ?, error = ? WHERE id = ?");
    s.bind(1, to_string(result.status))
        .bind(2, result.finished_at)
        .bind(3, result.metrics)
        .bind(4, result.abort_reason)
        .bind(5, result.abort_detail)
        .bind(6, result.abort_time_s)
        .bind(7, result.error)
        .bind(8, id)
        .run();
  }
  for (const Signal& sig : signals) {
    auto s = db_.prepare(
        "INSERT INTO run_signals (run_id, name, dt_s, samples, data) VALUES (?, ?, ?, ?, ?)");
    s.bind(1, id)
        .bind(2, sig.name)
        .bind(3, sig.dt_s)
        .bind(4, static_cast<std::int64_t>(sig.samples.size()))
        .bind_blob(5, encode_f64(sig.samples))
        .run();
  }
  t.commit();
}

std::optional<RunRecord> RunRepository::get(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kSelect) + "WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_run(s);
}

std::vector<RunRecord> RunRepository::list(const RunFilter& filter, const Page& page) {
  validate(page);
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kSelect) + kWhere + "ORDER BY id DESC LIMIT ?3 OFFSET ?4");
  bind_filter(s, filter);
  s.bind(3, page.limit).bind(4, page.offset);
  std::vector<RunRecord> out;
  while (s.step()) out.push_back(read_run(s));
  return out;
}

std::int64_t RunRepository::count(const RunFilter& filter) {
  auto lock = db_.lock();
  auto s = db_.prepare(std::string("SELECT count(*) FROM runs ") + kWhere);
  bind_filter(s, filter);
  s.step();
  return s.column_int64(0);
}

std::vector<Signal> RunRepository::get_signals(std::int64_t id,
                                               std::span<const std::string> names) {
  auto lock = db_.lock();
  std::vector<Signal> out;
  auto read = [&](Statement& s) {
    while (s.step()) {
      out.push_back({s.column_text(0), s.column_double(1), decode_f64(s.column_blob(2))});
    }
  };
  if (names.empty()) {
    auto s = db_.prepare("SELECT name, dt_s, data FROM run_signals WHERE run_id = ? ORDER BY name");
    s.bind(1, id);
    read(s);
    return out;
  }
  for (const std::string& name : names) {
    auto s = db_.prepare("SELECT name, dt_s, data FROM run_signals WHERE run_id = ? AND name = ?");
    s.bind(1, id).bind(2, name);
    read(s);
  }
  return out;
}

std::vector<SignalInfo> RunRepository::signal_info(std::int64_t id) {
  auto lock = db_.lock();
  auto s =
      db_.prepare("SELECT name, dt_s, samples FROM run_signals WHERE run_id = ? ORDER BY name");
  s.bind(1, id);
  std::vector<SignalInfo> out;
  while (s.step()) out.push_back({s.column_text(0), s.column_double(1), s.column_int64(2)});
  return out;
}

}  // namespace shakelab::storage

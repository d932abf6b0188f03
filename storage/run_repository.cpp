#include "storage/run_repository.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "storage/errors.hpp"
#include "storage/ownership.hpp"
#include "storage/signal_codec.hpp"

namespace shakelab::storage {

namespace {

constexpr const char* kSelect =
    "SELECT id, table_name, spec_id, identification_id, status, level_db, request, created_at, "
    "started_at, finished_at, created_by, metrics, abort_reason, abort_detail, abort_time_s, "
    "error, signals_deleted_at FROM runs ";

// Only the conditions given, so that the planner can use runs_by_table / runs_by_spec (an
// `(?N IS NULL OR column = ?N)` form defeats the index: with 10,000 runs of two tables the
// first page of one table took 6 ms of CPU instead of 0.1 ms). At most 8 distinct statements,
// each prepared once. Parameters are numbered in order (PostgreSQL refuses an unused one).
std::string where_of(const RunFilter& f, const std::optional<std::string>& table) {
  std::string w = "WHERE 1 = 1 ";
  if (f.spec_id) w += "AND spec_id = ? ";
  if (f.status) w += "AND status = ? ";
  if (table) w += "AND table_name = ? ";
  return w;
}

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.id = s.column_int64(0);
  r.table_name = s.column_text(1);
  r.spec_id = s.column_int64(2);
  r.identification_id = s.column_optional_int64(3);
  r.status = parse_run_status(s.column_text(4));
  r.level_db = s.column_double(5);
  r.request = s.column_text(6);
  r.created_at = s.column_text(7);
  r.started_at = s.column_optional_text(8);
  r.finished_at = s.column_optional_text(9);
  r.created_by = s.column_text(10);
  r.metrics = s.column_optional_text(11);
  r.abort_reason = s.column_optional_text(12);
  r.abort_detail = s.column_optional_text(13);
  r.abort_time_s = s.column_optional_double(14);
  r.error = s.column_optional_text(15);
  r.signals_deleted_at = s.column_optional_text(16);
  return r;
}

// Binds what where_of() asked for; returns the next parameter index.
int bind_filter(Statement& s, const RunFilter& f, const std::optional<std::string>& table) {
  int i = 1;
  if (f.spec_id) s.bind(i++, *f.spec_id);
  if (f.status) s.bind(i++, to_string(*f.status));
  if (table) s.bind(i++, *table);
  return i;
}

std::string run_text(std::int64_t id) { return "run " + std::to_string(id); }

bool is_terminal(RunStatus s) { return s != RunStatus::kQueued && s != RunStatus::kRunning; }

}  // namespace

std::int64_t RunRepository::insert(const NewRun& run) {
  if (!std::isfinite(run.level_db)) {
    throw std::invalid_argument("run level_db = " + std::to_string(run.level_db) +
                                " is not finite");
  }
  Transaction t(db_);
  // Checked explicitly for a NotFound naming the id; the foreign keys remain the guarantee.
  const std::string spec = "spec " + std::to_string(run.spec_id);
  detail::require_own(detail::owner_of(db_, "specs", run.spec_id, spec), table_, spec);
  if (run.identification_id) {
    const std::string ident = "identification " + std::to_string(*run.identification_id);
    detail::require_own(detail::owner_of(db_, "identifications", *run.identification_id, ident),
                        table_, ident);
  }
  auto s = db_.prepare(
      "INSERT INTO runs (table_name, spec_id, identification_id, status, level_db, request, "
      "created_at, created_by) VALUES (?, ?, ?, 'queued', ?, ?, ?, ?) RETURNING id");
  const auto id = s.bind(1, table_)
                      .bind(2, run.spec_id)
                      .bind(3, run.identification_id)
                      .bind(4, run.level_db)
                      .bind(5, run.request)
                      .bind(6, run.created_at)
                      .bind(7, run.created_by)
                      .run_returning_id();

  t.commit();
  return id;
}

void RunRepository::mark_running(std::int64_t id, const std::string& started_at) {
  Transaction t(db_);
  const auto status = parse_run_status(detail::own_status(db_, "runs", id, table_, run_text(id)));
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
      result.status != RunStatus::kFailed && result.status != RunStatus::kInterrupted) {
    throw std::invalid_argument("run " + std::to_string(id) + " cannot finish as '" +
                                std::string(to_string(result.status)) +
                                "' (completed, aborted, failed or interrupted)");
  }
  for (const Signal& sig : signals) {
    if (sig.name.empty()) throw std::invalid_argument("signal name must not be empty");
    if (!std::isfinite(sig.dt_s) || sig.dt_s <= 0.0) {
      throw std::invalid_argument("signal '" + sig.name + "' dt_s = " + std::to_string(sig.dt_s) +
                                  " must be finite and > 0");
    }
  }
  // Compressed before the transaction: other threads keep the connection meanwhile.
  std::vector<EncodedSignal> encoded;
  encoded.reserve(signals.size());
  for (const Signal& sig : signals) encoded.push_back(encode_signal(sig.samples));

  Transaction t(db_);
  const auto status = parse_run_status(detail::own_status(db_, "runs", id, table_, run_text(id)));
  if (is_terminal(status)) {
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
  for (std::size_t i = 0; i < signals.size(); ++i) {
    auto s = db_.prepare(
        "INSERT INTO run_signals (run_id, name, dt_s, samples, codec, stored_bytes, data) "
        "VALUES (?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, id)
        .bind(2, signals[i].name)
        .bind(3, signals[i].dt_s)
        .bind(4, static_cast<std::int64_t>(signals[i].samples.size()))
        .bind(5, encoded[i].codec)
        .bind(6, static_cast<std::int64_t>(encoded[i].bytes.size()))
        .bind_blob(7, encoded[i].bytes)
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
  const auto table = detail::table_param(filter.table, table_);
  auto lock = db_.lock();
  auto s = db_.prepare(std::string(kSelect) + where_of(filter, table) +
                       "ORDER BY id DESC LIMIT ? OFFSET ?");
  const int next = bind_filter(s, filter, table);
  s.bind(next, page.limit).bind(next + 1, page.offset);
  std::vector<RunRecord> out;
  while (s.step()) out.push_back(read_run(s));
  return out;
}

std::int64_t RunRepository::count(const RunFilter& filter) {
  const auto table = detail::table_param(filter.table, table_);
  auto lock = db_.lock();
  auto s = db_.prepare(std::string("SELECT count(*) FROM runs ") + where_of(filter, table));
  bind_filter(s, filter, table);
  s.step();
  return s.column_int64(0);
}

std::vector<Signal> RunRepository::get_signals(std::int64_t id,
                                               std::span<const std::string> names) {
  auto lock = db_.lock();
  std::vector<Signal> out;
  auto read = [&](Statement& s) {
    while (s.step()) {
      out.push_back({s.column_text(0), s.column_double(1),
                     decode_signal(s.column_text(3), s.column_blob(4), s.column_int64(2))});
    }
  };
  constexpr const char* kColumns = "SELECT name, dt_s, samples, codec, data FROM run_signals ";
  if (names.empty()) {
    auto s = db_.prepare(std::string(kColumns) + "WHERE run_id = ? ORDER BY name");
    s.bind(1, id);
    read(s);
    return out;
  }
  for (const std::string& name : names) {
    auto s = db_.prepare(std::string(kColumns) + "WHERE run_id = ? AND name = ?");
    s.bind(1, id).bind(2, name);
    read(s);
  }
  return out;
}

std::vector<SignalInfo> RunRepository::signal_info(std::int64_t id) {
  auto lock = db_.lock();
  auto s = db_.prepare(
      "SELECT name, dt_s, samples, codec, stored_bytes FROM run_signals WHERE run_id = ? "
      "ORDER BY name");
  s.bind(1, id);
  std::vector<SignalInfo> out;
  while (s.step()) {
    out.push_back({s.column_text(0), s.column_double(1), s.column_int64(2), s.column_text(3),
                   s.column_int64(4)});
  }
  return out;
}

SignalsRemoved RunRepository::remove_signals(std::int64_t id, const std::string& at) {
  Transaction t(db_);
  const auto status = parse_run_status(detail::own_status(db_, "runs", id, table_, run_text(id)));
  if (!is_terminal(status)) {
    throw Conflict(run_text(id) + " is " + std::string(to_string(status)) +
                   "; its signals can be deleted once it has finished");
  }
  SignalsRemoved out;
  {
    auto s = db_.prepare(
        "SELECT count(*), CAST(coalesce(sum(stored_bytes), 0) AS BIGINT), "
        "CAST(coalesce(sum(samples), 0) AS BIGINT) * 8 FROM run_signals WHERE run_id = ?");
    s.bind(1, id).step();
    out.signals = s.column_int64(0);
    out.stored_bytes = s.column_int64(1);
    out.raw_bytes = s.column_int64(2);
  }
  {
    auto s = db_.prepare("DELETE FROM run_signals WHERE run_id = ?");
    s.bind(1, id).run();
  }
  auto s = db_.prepare(
      "UPDATE runs SET signals_deleted_at = ? WHERE id = ? AND signals_deleted_at IS NULL");
  s.bind(1, at).bind(2, id).run();
  out.runs = db_.changes();
  if (out.runs > 0) out.run_ids.push_back(id);
  t.commit();
  return out;
}

SignalsRemoved RunRepository::prune(const std::string& cutoff, bool keep_approved,
                                    const std::string& at) {
  Transaction t(db_);
  // The runs to prune, kept in a temporary list so the three statements agree on them.
  constexpr const char* kVictims =
      "SELECT id FROM runs WHERE table_name = ?1 AND signals_deleted_at IS NULL "
      "AND status NOT IN ('queued', 'running') AND finished_at IS NOT NULL "
      "AND finished_at < ?2 AND (?3 = 0 OR identification_id IS NULL OR identification_id "
      "NOT IN (SELECT identification_id FROM identification_approvals "
      "WHERE superseded_at IS NULL AND table_name = ?1))";
  std::vector<std::int64_t> ids;
  {
    auto s = db_.prepare(kVictims);
    s.bind(1, table_).bind(2, cutoff).bind(3, keep_approved ? 1 : 0);
    while (s.step()) ids.push_back(s.column_int64(0));
  }
  SignalsRemoved out;
  for (const auto id : ids) {
    const auto one = remove_signals(id, at);
    out.runs += one.runs;
    out.signals += one.signals;
    out.stored_bytes += one.stored_bytes;
    out.raw_bytes += one.raw_bytes;
    out.run_ids.insert(out.run_ids.end(), one.run_ids.begin(), one.run_ids.end());
  }
  std::sort(out.run_ids.begin(), out.run_ids.end());
  t.commit();
  return out;
}

}  // namespace shakelab::storage

#pragma once
/// @file
/// Runs of a spec: status, metrics (JSON) and the archived time histories (one row per signal,
/// compressed losslessly: signal_codec.hpp). A run's result and all its signals are committed
/// in one transaction. Retention deletes a run's signals and keeps the run and its metrics.
/// Not RT-safe: the server writes here from its job thread after the loop has finished.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "storage/database.hpp"
#include "storage/records.hpp"

namespace shakelab::storage {

struct NewRun {
  std::int64_t spec_id = 0;
  std::optional<std::int64_t> identification_id;  ///< none for open_loop
  double level_db = 0.0;
  std::string request;  ///< the run request body (JSON)
  std::string created_at;
  std::string created_by;
};

struct RunRecord {
  std::int64_t id = 0;
  std::string table_name;  ///< the shake table that ran it
  std::int64_t spec_id = 0;
  std::optional<std::int64_t> identification_id;
  RunStatus status = RunStatus::kQueued;
  double level_db = 0.0;
  std::string request;
  std::string created_at;
  std::optional<std::string> started_at;
  std::optional<std::string> finished_at;
  std::string created_by;
  std::optional<std::string> metrics;  ///< JSON
  std::optional<std::string> abort_reason;
  std::optional<std::string> abort_detail;
  std::optional<double> abort_time_s;             ///< run time of the abort [s]
  std::optional<std::string> error;               ///< failure message or interruption reason
  std::optional<std::string> signals_deleted_at;  ///< set when retention removed the signals
};

/// One archived time history: samples at constant step dt_s [s] from t = 0.
struct Signal {
  std::string name;  ///< aref, a, err, x, dp, ysp, u, ...
  double dt_s = 0.0;
  std::vector<double> samples;
};

/// A signal's metadata without its samples.
struct SignalInfo {
  std::string name;
  double dt_s = 0.0;
  std::int64_t samples = 0;
  std::string codec;              ///< signal_codec.hpp name
  std::int64_t stored_bytes = 0;  ///< bytes of the encoded samples (8 * samples uncompressed)
};

/// What a deletion of signals freed.
struct SignalsRemoved {
  std::int64_t runs = 0;              ///< runs whose signals were deleted now
  std::int64_t signals = 0;           ///< signal rows deleted
  std::int64_t stored_bytes = 0;      ///< their encoded size (what the archive held)
  std::int64_t raw_bytes = 0;         ///< their size as raw float64 (8 bytes per sample)
  std::vector<std::int64_t> run_ids;  ///< the runs of `runs`, ascending
};

/// The outcome passed to finish(). status must be completed, aborted or failed.
struct RunResult {
  RunStatus status = RunStatus::kCompleted;
  std::string finished_at;
  std::optional<std::string> metrics;
  std::optional<std::string> abort_reason;
  std::optional<std::string> abort_detail;
  std::optional<double> abort_time_s;
  std::optional<std::string> error;
};

struct RunFilter {
  std::optional<std::int64_t> spec_id;
  std::optional<RunStatus> status;
  TableSelector table;  ///< records.hpp: "" this table, "*" all, or a name
};

/// Runs of every table; this repository creates and changes those of `table` (this server's
/// shake table) only: a change to another table's run throws ForeignTable.
class RunRepository {
 public:
  RunRepository(Database& db, const std::string& table) : db_(db), table_(table) {}

  /// A new run of this table, status queued. NotFound for a missing spec or identification,
  /// ForeignTable for another table's (a run uses this table's spec and hydraulics).
  std::int64_t insert(const NewRun& run);
  /// queued -> running. NotFound / Conflict.
  void mark_running(std::int64_t id, const std::string& started_at);
  /// queued|running -> result.status, with metrics, abort fields and all `signals`, in ONE
  /// transaction: on any failure (e.g. ConstraintError for a signal name given twice) nothing
  /// of the result is written and the run keeps its previous status. NotFound / Conflict;
  /// std::invalid_argument for a non-terminal status, an empty name or dt_s not finite > 0.
  /// (interrupted: a server that stopped the run safely at its shutdown keeps its record.)
  void finish(std::int64_t id, const RunResult& result, std::span<const Signal> signals);

  std::optional<RunRecord> get(std::int64_t id);
  /// Newest first, filtered.
  std::vector<RunRecord> list(const RunFilter& filter, const Page& page);
  std::int64_t count(const RunFilter& filter = {});

  /// The named signals in the order asked (all, by name, when `names` is empty); names not
  /// stored are left out.
  std::vector<Signal> get_signals(std::int64_t id, std::span<const std::string> names = {});
  /// Names, steps, lengths and stored sizes of the stored signals, by name.
  std::vector<SignalInfo> signal_info(std::int64_t id);

  /// Retention: deletes the signals of a finished run of this table and stamps
  /// signals_deleted_at = `at`; the run, its metrics and status stay. A second call frees
  /// nothing (runs = 0). NotFound / ForeignTable; Conflict while the run is queued or running.
  SignalsRemoved remove_signals(std::int64_t id, const std::string& at);
  /// Retention: remove_signals() for every run of this table finished before `cutoff` (RFC
  /// 3339) and not yet pruned. `keep_approved`: keep the runs made with this table's currently
  /// approved identification. One transaction.
  SignalsRemoved prune(const std::string& cutoff, bool keep_approved, const std::string& at);

 private:
  Database& db_;
  const std::string& table_;
};

}  // namespace shakelab::storage

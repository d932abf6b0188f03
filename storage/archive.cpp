#include "storage/archive.hpp"

#include <chrono>
#include <thread>

#include "storage/errors.hpp"
#include "storage/migrations.hpp"

namespace shakelab::storage {

namespace {

std::string validated(std::string name) {
  validate_table_name(name);
  return name;
}

}  // namespace

Archive::Archive(const std::string& url, std::string table_name)
    : table_(validated(std::move(table_name))),
      db_(open_database(url)),
      specs_(*db_, table_),
      identifications_(*db_, table_),
      runs_(*db_, table_),
      audit_(*db_, table_),
      tokens_(*db_) {
  migrate(*db_);
}

void Archive::claim_table(std::chrono::milliseconds wait) {
  // A server killed a moment ago may still hold the claim until PostgreSQL notices its closed
  // connection: a restart waits for it a while before giving up.
  const auto deadline = std::chrono::steady_clock::now() + wait;
  bool claimed = db_->try_claim("table:" + table_);
  while (!claimed && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    claimed = db_->try_claim("table:" + table_);
  }
  if (!claimed) {
    throw Conflict("table '" + table_ + "' is already served by another running server on " +
                   db_->location() + "; give this server its own table.name");
  }
}

RecoveryCount Archive::mark_interrupted_on_startup(std::string_view reason, const std::string& at) {
  Transaction t(*db_);
  RecoveryCount count;
  {
    auto s = db_->prepare(
        "UPDATE runs SET status = 'interrupted', finished_at = ?1, error = ?2 "
        "WHERE status IN ('queued', 'running') AND table_name = ?3");
    s.bind(1, at).bind(2, reason).bind(3, table_).run();
    count.runs = db_->changes();
  }
  {
    auto s = db_->prepare(
        "UPDATE identifications SET status = 'interrupted', finished_at = ?1, error = ?2 "
        "WHERE status IN ('queued', 'running') AND table_name = ?3");
    s.bind(1, at).bind(2, reason).bind(3, table_).run();
    count.identifications = db_->changes();
  }
  t.commit();
  return count;
}

ArchiveStats Archive::stats() {
  ArchiveStats out;
  out.database_bytes = db_->size_bytes();
  auto lock = db_->lock();
  {
    auto s = db_->prepare("SELECT count(*) FROM runs");
    s.step();
    out.runs = s.column_int64(0);
  }
  auto s = db_->prepare(
      "SELECT count(*), CAST(coalesce(sum(samples), 0) AS BIGINT) * 8, "
      "CAST(coalesce(sum(stored_bytes), 0) AS BIGINT) FROM run_signals");
  s.step();
  out.signals = s.column_int64(0);
  out.signal_raw_bytes = s.column_int64(1);
  out.signal_stored_bytes = s.column_int64(2);
  return out;
}

}  // namespace shakelab::storage

// Crash recovery: a child process writes running jobs and dies (_exit) in the middle of a
// run's finishing transaction (an SQLite file, or a PostgreSQL connection that drops); the
// parent reopens the archive, marks what was left running or
// queued as interrupted, and finds a consistent database with none of the half-written result.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include "storage/archive.hpp"
#include "storage/blob.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

// Exit codes of the child: 0 must never be seen (it dies before the commit).
constexpr int kDiedMidWrite = 42;

[[noreturn]] void child_writes_then_dies(const std::string& path) {
  try {
    Archive archive(path);
    const auto spec = archive.specs().insert(testing::sample_spec());
    const auto done = archive.runs().insert(testing::sample_run(spec));
    archive.runs().finish(done, testing::outcome(RunStatus::kCompleted, "t-done"), {});
    const auto running = archive.runs().insert(testing::sample_run(spec));
    archive.runs().mark_running(running, "t-start");
    archive.runs().insert(testing::sample_run(spec));  // stays queued
    const auto ident = archive.identifications().insert({"{}", "t0", "carol"});
    archive.identifications().mark_running(ident, "t1");

    // The run's result is being written when the process dies: a transaction with the run
    // row updated and megabytes of signals inserted, never committed.
    Transaction t(archive.database());
    auto& db = archive.database();
    {
      auto s = db.prepare("UPDATE runs SET status = 'completed', metrics = '{}' WHERE id = ?");
      s.bind(1, running).run();
    }
    const std::vector<double> samples(200000, 1.5);
    for (const char* name : {"aref", "a", "err"}) {
      auto s = db.prepare(
          "INSERT INTO run_signals (run_id, name, dt_s, samples, data) VALUES (?, ?, ?, ?, ?)");
      s.bind(1, running).bind(2, name).bind(3, 1e-4).bind(4, std::int64_t{200000});
      s.bind_blob(5, encode_f64(samples)).run();
    }
    _exit(kDiedMidWrite);  // no destructors, no rollback, no close
  } catch (...) {
    _exit(1);
  }
}

class CrashRecovery : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(CrashRecovery);

TEST_P(CrashRecovery, InterruptedAfterProcessDiesMidWrite) {
  const auto path = url();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) child_writes_then_dies(path);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  ASSERT_EQ(WEXITSTATUS(wstatus), kDiedMidWrite);

  Archive archive(path);
  EXPECT_EQ(archive.integrity_check(), "ok");
  const auto count = archive.mark_interrupted_on_startup("server restarted after a crash",
                                                         "2026-12-14T12:00:00.000Z");
  EXPECT_EQ(count.runs, 2);  // the running one and the queued one
  EXPECT_EQ(count.identifications, 1);
  EXPECT_EQ(count.total(), 3);

  const auto runs = archive.runs().list({}, {10, 0});  // newest first: queued, running, done
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[2].status, RunStatus::kCompleted);  // finished before the crash: untouched
  EXPECT_EQ(runs[2].finished_at, "t-done");
  for (int i : {0, 1}) {
    EXPECT_EQ(runs[i].status, RunStatus::kInterrupted);
    EXPECT_EQ(runs[i].error, "server restarted after a crash");
    EXPECT_EQ(runs[i].finished_at, "2026-12-14T12:00:00.000Z");
  }
  EXPECT_FALSE(runs[1].metrics.has_value());                    // the uncommitted update is gone
  EXPECT_TRUE(archive.runs().get_signals(runs[1].id).empty());  // and so are its signals
  const auto ident = archive.identifications().list({10, 0});
  ASSERT_EQ(ident.size(), 1u);
  EXPECT_EQ(ident[0].status, IdentificationStatus::kInterrupted);
  EXPECT_EQ(ident[0].error, "server restarted after a crash");

  // Nothing is resumed, and a second start-up finds nothing left to recover.
  EXPECT_EQ(archive.mark_interrupted_on_startup("again").total(), 0);
  EXPECT_EQ(archive.integrity_check(), "ok");
}

}  // namespace
}  // namespace shakelab::storage

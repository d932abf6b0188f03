// The connection is shared by the server's threads: concurrent appends and transactions from
// several threads all land, and no transaction interleaves with another thread's statements.

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "storage/archive.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class ThreadSafety : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(ThreadSafety);

TEST_P(ThreadSafety, ConcurrentWritersAndReaders) {
  // In memory: the mutex is the subject here, not durability (a file pays an fsync per commit).
  Archive archive(private_url());
  const auto spec = archive.specs().insert(testing::sample_spec());
  constexpr int kThreads = 4;
  constexpr int kPerThread = 50;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kPerThread; ++i) {
        archive.audit().append(
            {0, "t", "thread" + std::to_string(t), "operator", "a", "x", 200, ""});
        const auto run = archive.runs().insert(testing::sample_run(spec));
        archive.runs().finish(run, testing::outcome(RunStatus::kCompleted, "t"),
                              std::vector<Signal>{{"a", 1e-4, {double(t), double(i)}}});
        archive.runs().list({}, {5, 0});
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(archive.audit().count(), kThreads * kPerThread);
  EXPECT_EQ(archive.runs().count({spec, RunStatus::kCompleted, ""}), kThreads * kPerThread);
  auto lock = archive.database().lock();
  auto s = archive.database().prepare("SELECT count(*) FROM run_signals");
  s.step();
  EXPECT_EQ(s.column_int64(0), kThreads * kPerThread);
}

}  // namespace
}  // namespace shakelab::storage

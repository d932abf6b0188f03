// A fleet of tables on one archive: listings per table by default and across tables on
// request, another table's records readable but not writable, approvals and crash recovery per
// table, one live server per table name, and concurrent writers without id clashes.

#include <gtest/gtest.h>

#include <set>
#include <thread>
#include <vector>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class Fleet : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(Fleet);

TEST_P(Fleet, ListingsDefaultToThisTableAndSpanTheFleetOnRequest) {
  auto east = open("east");
  auto west = open("west");
  const auto e1 = east->specs().insert(testing::sample_spec("e1"));
  const auto w1 = west->specs().insert(testing::sample_spec("w1"));
  const auto e2 = east->specs().insert(testing::sample_spec("e2"));
  west->runs().insert(testing::sample_run(w1));
  east->runs().insert(testing::sample_run(e1));
  east->identifications().insert({"{}", "t", "carol"});

  EXPECT_EQ(east->specs().count(), 2);
  EXPECT_EQ(west->specs().count(), 1);
  EXPECT_EQ(east->specs().count("*"), 3);
  EXPECT_EQ(east->specs().count("west"), 1);
  EXPECT_EQ(east->specs().count("north"), 0);
  const auto own = east->specs().list({10, 0});
  ASSERT_EQ(own.size(), 2u);
  EXPECT_EQ(own[0].id, e2);
  EXPECT_EQ(own[0].table_name, "east");
  const auto all = west->specs().list({10, 0}, SpecFields::kSummary, "*");
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[1].id, w1);
  EXPECT_EQ(all[1].table_name, "west");

  EXPECT_EQ(east->runs().count(), 1);
  EXPECT_EQ(east->runs().count({std::nullopt, std::nullopt, "*"}), 2);
  EXPECT_EQ(west->runs().list({std::nullopt, std::nullopt, "east"}, {10, 0})[0].table_name, "east");
  EXPECT_EQ(west->identifications().count(), 0);
  EXPECT_EQ(west->identifications().count("*"), 1);
  EXPECT_EQ(west->identifications().list({10, 0}, "east").size(), 1u);
  // Any table's record can be read by id.
  EXPECT_EQ(west->specs().get(e1)->table_name, "east");
  EXPECT_THROW(east->specs().count("bad name"), std::invalid_argument);
}

TEST_P(Fleet, TablesOfTheArchiveWithTheirCounts) {
  auto east = open("east");
  // A server with no records yet still sees its own table.
  auto lone = east->tables();
  ASSERT_EQ(lone.size(), 1u);
  EXPECT_EQ(lone[0].name, "east");
  EXPECT_EQ(lone[0].runs + lone[0].specs + lone[0].identifications, 0);
  EXPECT_FALSE(lone[0].last_activity_at.has_value());

  auto west = open("west");
  auto north = open("north");
  const auto w = west->specs().insert(testing::sample_spec("w"));
  west->specs().insert(testing::sample_spec("w2"));
  west->runs().insert(testing::sample_run(w));
  west->runs().insert(testing::sample_run(w));
  west->runs().insert(testing::sample_run(w));
  east->identifications().insert({"{}", "2026-12-15T08:00:00.000Z", "carol"});
  const auto t = north->tables();  // north has no records: listed as its own, between the two
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].name, "east");
  EXPECT_EQ(t[0].identifications, 1);
  EXPECT_EQ(t[0].last_activity_at, "2026-12-15T08:00:00.000Z");
  EXPECT_EQ(t[1].name, "north");
  EXPECT_EQ(t[1].runs, 0);
  EXPECT_EQ(t[2].name, "west");
  EXPECT_EQ(t[2].specs, 2);
  EXPECT_EQ(t[2].runs, 3);
  EXPECT_EQ(t[2].identifications, 0);
  // the newer of the spec (10:00) and run (10:05) stamps
  EXPECT_EQ(t[2].last_activity_at, "2026-12-14T10:05:00.000Z");
  EXPECT_EQ(east->tables().size(), 2u);  // north made nothing: only in its own view
}

TEST_P(Fleet, OtherTablesRecordsAreReadOnly) {
  auto east = open("east");
  auto west = open("west");
  const auto spec = west->specs().insert(testing::sample_spec());
  const auto ident = testing::completed_identification(west->identifications(), "t");
  const auto run = west->runs().insert(testing::sample_run(spec, ident));
  const auto queued = west->identifications().insert({"{}", "t", "carol"});

  EXPECT_THROW(east->specs().remove(spec), ForeignTable);
  EXPECT_THROW(east->runs().insert(testing::sample_run(spec)), ForeignTable);
  const auto own_spec = east->specs().insert(testing::sample_spec());
  EXPECT_THROW(east->runs().insert(testing::sample_run(own_spec, ident)), ForeignTable);
  EXPECT_THROW(east->runs().mark_running(run, "t"), ForeignTable);
  EXPECT_THROW(east->runs().finish(run, testing::outcome(RunStatus::kCompleted, "t"), {}),
               ForeignTable);
  EXPECT_THROW(east->runs().remove_signals(run, "t"), ForeignTable);
  EXPECT_THROW(east->identifications().approve(ident, "eve", "t"), ForeignTable);
  EXPECT_THROW(east->identifications().mark_running(queued, "t"), ForeignTable);
  EXPECT_THROW(east->identifications().fail(queued, "t", "no"), ForeignTable);
  // Nothing changed, and the owner still can.
  EXPECT_EQ(west->runs().get(run)->status, RunStatus::kQueued);
  EXPECT_FALSE(west->identifications().get(ident)->approved);
  west->runs().finish(run, testing::outcome(RunStatus::kCompleted, "t"), {});
  EXPECT_EQ(west->specs().remove(spec), DeleteResult::kInUse);
}

TEST_P(Fleet, EachTableHasItsOwnApprovedIdentification) {
  auto east = open("east");
  auto west = open("west");
  const auto e = testing::completed_identification(east->identifications(), "t1");
  const auto w = testing::completed_identification(west->identifications(), "t2");
  east->identifications().approve(e, "eve", "t3");
  west->identifications().approve(w, "wes", "t4");
  EXPECT_EQ(east->identifications().approved_id(), e);
  EXPECT_EQ(west->identifications().approved_id(), w);
  EXPECT_TRUE(east->identifications().get(e)->approved);
  EXPECT_EQ(east->identifications().approval_history().size(), 1u);
  // A second approval on east supersedes only east's.
  const auto e2 = testing::completed_identification(east->identifications(), "t5");
  east->identifications().approve(e2, "eve", "t6");
  EXPECT_EQ(east->identifications().approved_id(), e2);
  EXPECT_EQ(west->identifications().approved_id(), w);
  EXPECT_EQ(west->identifications().approvals(w)[0].superseded_at, std::nullopt);
}

TEST_P(Fleet, RecoveryTouchesOnlyThisTablesJobs) {
  auto east = open("east");
  auto west = open("west");
  for (auto* a : {east.get(), west.get()}) {
    const auto spec = a->specs().insert(testing::sample_spec());
    const auto run = a->runs().insert(testing::sample_run(spec));
    a->runs().mark_running(run, "t");
    a->identifications().insert({"{}", "t", "carol"});
  }
  const auto count = east->mark_interrupted_on_startup("east restarted", "t9");
  EXPECT_EQ(count.runs, 1);
  EXPECT_EQ(count.identifications, 1);
  EXPECT_EQ(east->runs().list({}, {10, 0})[0].status, RunStatus::kInterrupted);
  EXPECT_EQ(west->runs().list({}, {10, 0})[0].status, RunStatus::kRunning);
  EXPECT_EQ(west->identifications().list({10, 0})[0].status, IdentificationStatus::kQueued);
}

TEST_P(Fleet, OneLiveServerPerTableName) {
  auto first = open("east");
  first->claim_table();
  auto second = open("east");
  EXPECT_THROW(second->claim_table(std::chrono::milliseconds(0)), Conflict);
  auto other = open("west");
  EXPECT_NO_THROW(other->claim_table());
  first.reset();  // the first server goes away: its claim with it
  EXPECT_NO_THROW(second->claim_table());
}

TEST_P(Fleet, ConcurrentWritersGetDistinctIds) {
  constexpr int kServers = 2;
  constexpr int kThreads = 2;
  constexpr int kPerThread = 15;
  std::vector<std::unique_ptr<Archive>> servers;
  std::vector<std::int64_t> specs;
  for (int i = 0; i < kServers; ++i) {
    servers.push_back(open("t" + std::to_string(i)));
    specs.push_back(servers.back()->specs().insert(testing::sample_spec()));
  }
  std::vector<std::vector<std::int64_t>> ids(kServers * kThreads);
  std::vector<std::thread> threads;
  for (int s = 0; s < kServers; ++s) {
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, s, t] {
        Archive& a = *servers[static_cast<std::size_t>(s)];
        for (int i = 0; i < kPerThread; ++i) {
          const auto run = a.runs().insert(testing::sample_run(specs[static_cast<std::size_t>(s)]));
          a.runs().finish(run, testing::outcome(RunStatus::kCompleted, "t"),
                          std::vector<Signal>{{"a", 1e-4, {double(s), double(i)}}});
          ids[static_cast<std::size_t>(s * kThreads + t)].push_back(run);
        }
      });
    }
  }
  for (auto& th : threads) th.join();
  std::set<std::int64_t> distinct;
  for (const auto& v : ids) distinct.insert(v.begin(), v.end());
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(kServers * kThreads * kPerThread));
  EXPECT_EQ(servers[0]->runs().count(), kThreads * kPerThread);
  EXPECT_EQ(servers[0]->runs().count({std::nullopt, RunStatus::kCompleted, "*"}),
            kServers * kThreads * kPerThread);
}

TEST(TableNames, AreValidated) {
  EXPECT_THROW(Archive(":memory:", ""), std::invalid_argument);
  EXPECT_THROW(Archive(":memory:", "*"), std::invalid_argument);
  EXPECT_THROW(Archive(":memory:", "a/b"), std::invalid_argument);
  EXPECT_THROW(Archive(":memory:", std::string(65, 'a')), std::invalid_argument);
  EXPECT_NO_THROW(Archive(":memory:", "Lab-2.table_B"));
}

}  // namespace
}  // namespace shakelab::storage

// Retention: deleting a run's signals keeps the run and its metrics; prune by age, optionally
// keeping the runs of the approved identification, and only of this table; the archive's
// sizes follow.

#include <gtest/gtest.h>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class Retention : public testing::BackendTest {
 protected:
  // A finished run with two signals of 1000 samples.
  std::int64_t finished_run(Archive& a, std::int64_t spec, std::optional<std::int64_t> ident,
                            const std::string& finished_at) {
    const auto run = a.runs().insert(testing::sample_run(spec, ident));
    RunResult r = testing::outcome(RunStatus::kCompleted, finished_at);
    r.metrics = R"({"accel_error_rms_m_s2":0.1})";
    std::vector<double> ramp(1000);
    for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = 1e-3 * static_cast<double>(i);
    a.runs().finish(run, r, std::vector<Signal>{{"a", 1e-4, ramp}, {"aref", 1e-4, ramp}});
    return run;
  }
};
SHAKELAB_BOTH_BACKENDS(Retention);

TEST_P(Retention, DeletingSignalsKeepsTheRunAndItsMetrics) {
  auto a = open();
  const auto spec = a->specs().insert(testing::sample_spec());
  const auto run = finished_run(*a, spec, std::nullopt, "2026-01-01T00:00:00.000Z");
  const auto before = a->stats();
  EXPECT_EQ(before.signals, 2);
  EXPECT_EQ(before.signal_raw_bytes, 2 * 1000 * 8);
  EXPECT_GT(before.signal_stored_bytes, 0);
  EXPECT_GT(before.database_bytes, 0);

  const auto removed = a->runs().remove_signals(run, "2026-02-01T00:00:00.000Z");
  EXPECT_EQ(removed.runs, 1);
  EXPECT_EQ(removed.signals, 2);
  EXPECT_EQ(removed.stored_bytes, before.signal_stored_bytes);
  EXPECT_EQ(removed.raw_bytes, 2 * 1000 * 8);
  EXPECT_EQ(removed.run_ids, std::vector<std::int64_t>{run});
  const auto rec = a->runs().get(run);
  EXPECT_EQ(rec->status, RunStatus::kCompleted);
  EXPECT_EQ(rec->metrics, R"({"accel_error_rms_m_s2":0.1})");
  EXPECT_EQ(rec->signals_deleted_at, "2026-02-01T00:00:00.000Z");
  EXPECT_TRUE(a->runs().get_signals(run).empty());
  EXPECT_TRUE(a->runs().signal_info(run).empty());
  EXPECT_EQ(a->stats().signals, 0);
  EXPECT_EQ(a->stats().runs, 1);

  // Again: nothing more to free, the first stamp stays.
  EXPECT_EQ(a->runs().remove_signals(run, "2026-03-01T00:00:00.000Z").runs, 0);
  EXPECT_EQ(a->runs().get(run)->signals_deleted_at, "2026-02-01T00:00:00.000Z");
  EXPECT_THROW(a->runs().remove_signals(run + 100, "t"), NotFound);
  const auto running = a->runs().insert(testing::sample_run(spec));
  EXPECT_THROW(a->runs().remove_signals(running, "t"), Conflict);
}

TEST_P(Retention, PruneByAgeKeepsApprovedAndOtherTables) {
  auto a = open("east");
  auto other = open("west");
  const auto spec = a->specs().insert(testing::sample_spec());
  const auto old_ident = testing::completed_identification(a->identifications(), "t");
  const auto approved = testing::completed_identification(a->identifications(), "t");
  a->identifications().approve(approved, "eve", "t");
  const auto old_open_loop = finished_run(*a, spec, std::nullopt, "2026-01-01T00:00:00.000Z");
  const auto old_superseded = finished_run(*a, spec, old_ident, "2026-01-02T00:00:00.000Z");
  const auto old_approved = finished_run(*a, spec, approved, "2026-01-03T00:00:00.000Z");
  const auto recent = finished_run(*a, spec, approved, "2026-06-01T00:00:00.000Z");
  const auto unfinished = a->runs().insert(testing::sample_run(spec));
  const auto other_spec = other->specs().insert(testing::sample_spec());
  const auto other_old = finished_run(*other, other_spec, std::nullopt, "2025-01-01T00:00:00.000Z");

  const auto kept = a->runs().prune("2026-03-01T00:00:00.000Z", true, "2026-07-01T00:00:00.000Z");
  EXPECT_EQ(kept.runs, 2);
  EXPECT_EQ(kept.signals, 4);
  EXPECT_EQ(kept.raw_bytes, 4 * 1000 * 8);
  EXPECT_EQ(kept.run_ids, (std::vector<std::int64_t>{old_open_loop, old_superseded}));
  EXPECT_TRUE(a->runs().get(old_open_loop)->signals_deleted_at.has_value());
  EXPECT_TRUE(a->runs().get(old_superseded)->signals_deleted_at.has_value());
  EXPECT_FALSE(a->runs().get(old_approved)->signals_deleted_at.has_value());
  EXPECT_FALSE(a->runs().get(recent)->signals_deleted_at.has_value());
  EXPECT_FALSE(a->runs().get(unfinished)->signals_deleted_at.has_value());
  EXPECT_EQ(other->runs().get_signals(other_old).size(), 2u);

  const auto rest = a->runs().prune("2026-03-01T00:00:00.000Z", false, "2026-07-02T00:00:00.000Z");
  EXPECT_EQ(rest.runs, 1);  // the approved identification's old run now goes too
  EXPECT_TRUE(a->runs().get(old_approved)->signals_deleted_at.has_value());
  EXPECT_EQ(a->runs().get_signals(recent).size(), 2u);
  EXPECT_EQ(a->runs().prune("2026-03-01T00:00:00.000Z", false, "t").runs, 0);
}

}  // namespace
}  // namespace shakelab::storage

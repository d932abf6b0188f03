// Runs: round trip, filters and counts, guarded transitions, signals selected by name, and a
// finish() that is all or nothing.

#include <gtest/gtest.h>

#include <memory>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class RunRepositoryTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    archive_ptr_ = std::make_unique<Archive>(private_url());
    spec_ = archive().specs().insert(testing::sample_spec());
    ident_ = testing::completed_identification(archive().identifications(), "t");
  }
  Archive& archive() { return *archive_ptr_; }
  std::unique_ptr<Archive> archive_ptr_;
  std::int64_t spec_ = 0;
  std::int64_t ident_ = 0;
};
SHAKELAB_BOTH_BACKENDS(RunRepositoryTest);

TEST_P(RunRepositoryTest, RoundTrip) {
  auto& runs = archive().runs();
  const NewRun in = testing::sample_run(spec_, ident_);
  const auto id = runs.insert(in);
  auto rec = runs.get(id);
  ASSERT_TRUE(rec.has_value());
  EXPECT_EQ(rec->spec_id, spec_);
  EXPECT_EQ(rec->identification_id, ident_);
  EXPECT_EQ(rec->status, RunStatus::kQueued);
  EXPECT_EQ(rec->level_db, -6.0);
  EXPECT_EQ(rec->request, in.request);
  EXPECT_EQ(rec->created_at, in.created_at);
  EXPECT_EQ(rec->created_by, "bob");

  runs.mark_running(id, "2026-12-14T10:05:01.000Z");
  RunResult result{
      RunStatus::kAborted, "2026-12-14T10:05:09.000Z", R"({"accel_error_rms_m_s2":2.4})",
      "rms_error",         "2.4 m/s^2 > 2.0 m/s^2",    7.25,
      std::nullopt};
  runs.finish(id, result, {});
  rec = runs.get(id);
  EXPECT_EQ(rec->status, RunStatus::kAborted);
  EXPECT_EQ(rec->started_at, "2026-12-14T10:05:01.000Z");
  EXPECT_EQ(rec->finished_at, "2026-12-14T10:05:09.000Z");
  EXPECT_EQ(rec->metrics, R"({"accel_error_rms_m_s2":2.4})");
  EXPECT_EQ(rec->abort_reason, "rms_error");
  EXPECT_EQ(rec->abort_detail, "2.4 m/s^2 > 2.0 m/s^2");
  EXPECT_EQ(rec->abort_time_s, 7.25);
  EXPECT_FALSE(rec->error.has_value());

  const auto open_loop = runs.insert(testing::sample_run(spec_));
  EXPECT_FALSE(runs.get(open_loop)->identification_id.has_value());
}

TEST_P(RunRepositoryTest, InsertRefusesMissingReferences) {
  EXPECT_THROW(archive().runs().insert(testing::sample_run(spec_ + 100)), NotFound);
  EXPECT_THROW(archive().runs().insert(testing::sample_run(spec_, ident_ + 100)), NotFound);
  EXPECT_EQ(archive().runs().count(), 0);
}

TEST_P(RunRepositoryTest, ListFiltersBySpecAndStatus) {
  auto& runs = archive().runs();
  const auto other = archive().specs().insert(testing::sample_spec("other"));
  const auto r1 = runs.insert(testing::sample_run(spec_));
  const auto r2 = runs.insert(testing::sample_run(other));
  const auto r3 = runs.insert(testing::sample_run(spec_));
  runs.finish(r3,
              {RunStatus::kFailed, "t", std::nullopt, std::nullopt, std::nullopt, std::nullopt,
               "valve fault"},
              {});

  EXPECT_EQ(runs.count(), 3);
  EXPECT_EQ(runs.count({spec_, std::nullopt, ""}), 2);
  EXPECT_EQ(runs.count({other, std::nullopt, ""}), 1);
  EXPECT_EQ(runs.count({spec_, RunStatus::kQueued, ""}), 1);
  EXPECT_EQ(runs.count({std::nullopt, RunStatus::kFailed, ""}), 1);

  const auto of_spec = runs.list({spec_, std::nullopt, ""}, {10, 0});
  ASSERT_EQ(of_spec.size(), 2u);
  EXPECT_EQ(of_spec[0].id, r3);
  EXPECT_EQ(of_spec[1].id, r1);
  EXPECT_EQ(of_spec[0].error, "valve fault");
  const auto page = runs.list({}, {1, 1});
  ASSERT_EQ(page.size(), 1u);
  EXPECT_EQ(page[0].id, r2);
}

TEST_P(RunRepositoryTest, TransitionsAreGuarded) {
  auto& runs = archive().runs();
  const auto id = runs.insert(testing::sample_run(spec_));
  runs.mark_running(id, "t1");
  EXPECT_THROW(runs.mark_running(id, "t2"), Conflict);
  EXPECT_THROW(runs.finish(id, testing::outcome(RunStatus::kRunning, "t"), {}),
               std::invalid_argument);
  runs.finish(id, testing::outcome(RunStatus::kCompleted, "t3"), {});
  EXPECT_THROW(runs.finish(id, testing::outcome(RunStatus::kFailed, "t4"), {}), Conflict);
  EXPECT_EQ(runs.get(id)->status, RunStatus::kCompleted);
  EXPECT_THROW(runs.finish(id + 100, testing::outcome(RunStatus::kCompleted, "t"), {}), NotFound);
  const std::vector<Signal> bad{{"a", 0.0, {1.0}}};
  const auto other = runs.insert(testing::sample_run(spec_));
  EXPECT_THROW(runs.finish(other, testing::outcome(RunStatus::kCompleted, "t"), bad),
               std::invalid_argument);
}

TEST_P(RunRepositoryTest, SignalsByNameInRequestedOrder) {
  auto& runs = archive().runs();
  const auto id = runs.insert(testing::sample_run(spec_));
  const std::vector<Signal> signals{
      {"aref", 1e-4, {1, 2, 3}}, {"a", 1e-4, {4, 5, 6}}, {"u", 1e-4, {7, 8, 9}}};
  runs.finish(id, testing::outcome(RunStatus::kCompleted, "t"), signals);

  const std::vector<std::string> names{"u", "aref", "nope"};
  const auto got = runs.get_signals(id, names);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].name, "u");
  EXPECT_EQ(got[0].samples, (std::vector<double>{7, 8, 9}));
  EXPECT_EQ(got[1].name, "aref");
  EXPECT_EQ(got[1].samples, (std::vector<double>{1, 2, 3}));

  const auto info = runs.signal_info(id);
  ASSERT_EQ(info.size(), 3u);
  EXPECT_EQ(info[0].name, "a");
  EXPECT_EQ(info[0].samples, 3);
  EXPECT_EQ(info[0].dt_s, 1e-4);
}

TEST_P(RunRepositoryTest, FinishIsAtomic) {
  auto& runs = archive().runs();
  const auto id = runs.insert(testing::sample_run(spec_, ident_));
  runs.mark_running(id, "t1");
  // The third signal repeats a name: the (run_id, name) primary key fails mid-transaction,
  // after the run row was updated and two signals were inserted.
  const std::vector<Signal> signals{
      {"aref", 1e-4, {1, 2}}, {"a", 1e-4, {3, 4}}, {"aref", 1e-4, {5, 6}}};
  RunResult result = testing::outcome(RunStatus::kCompleted, "t2");
  result.metrics = R"({"accel_error_rms_m_s2":0.1})";
  EXPECT_THROW(runs.finish(id, result, signals), ConstraintError);

  const auto rec = runs.get(id);
  EXPECT_EQ(rec->status, RunStatus::kRunning);
  EXPECT_FALSE(rec->finished_at.has_value());
  EXPECT_FALSE(rec->metrics.has_value());
  EXPECT_TRUE(runs.get_signals(id).empty());
  EXPECT_FALSE(archive().database().in_transaction());

  // The run can still be finished properly afterwards.
  const std::vector<Signal> good{{"aref", 1e-4, {1, 2}}, {"a", 1e-4, {3, 4}}};
  runs.finish(id, result, good);
  EXPECT_EQ(runs.get(id)->status, RunStatus::kCompleted);
  EXPECT_EQ(runs.get_signals(id).size(), 2u);
}

}  // namespace
}  // namespace shakelab::storage

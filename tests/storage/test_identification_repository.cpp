// Identifications: lifecycle and its guarded transitions, atomic completion, approval that
// supersedes the previous one while the history is kept.

#include <gtest/gtest.h>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class IdentificationRepositoryTest : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(IdentificationRepositoryTest);

TEST_P(IdentificationRepositoryTest, LifecycleRoundTrip) {
  Archive archive(private_url());
  auto& repo = archive.identifications();
  const auto id = repo.insert({R"({"blocks":16})", "2026-12-14T09:00:00.000Z", "carol"});
  auto rec = repo.get(id);
  ASSERT_TRUE(rec.has_value());
  EXPECT_EQ(rec->status, IdentificationStatus::kQueued);
  EXPECT_EQ(rec->request, R"({"blocks":16})");
  EXPECT_EQ(rec->created_by, "carol");
  EXPECT_FALSE(rec->started_at.has_value());
  EXPECT_FALSE(rec->hydraulics.has_value());
  EXPECT_FALSE(rec->approved);

  repo.mark_running(id, "2026-12-14T09:00:01.000Z");
  EXPECT_EQ(repo.get(id)->status, IdentificationStatus::kRunning);
  EXPECT_EQ(repo.get(id)->started_at, "2026-12-14T09:00:01.000Z");

  IdentificationResult result{
      "2026-12-14T09:05:00.000Z", R"({"area_m2":0.0059})", R"({"min_coherence_in_band":0.93})", {}};
  result.spectra.real["freq_hz"] = {0.0, 0.05};
  repo.complete(id, result);
  rec = repo.get(id);
  EXPECT_EQ(rec->status, IdentificationStatus::kCompleted);
  EXPECT_EQ(rec->finished_at, "2026-12-14T09:05:00.000Z");
  EXPECT_EQ(rec->hydraulics, R"({"area_m2":0.0059})");
  EXPECT_EQ(rec->quality, R"({"min_coherence_in_band":0.93})");
  EXPECT_FALSE(rec->error.has_value());

  const auto failed = repo.insert({"{}", "2026-12-14T09:10:00.000Z", "carol"});
  repo.fail(failed, "2026-12-14T09:10:01.000Z", "coherence below floor");
  EXPECT_EQ(repo.get(failed)->status, IdentificationStatus::kFailed);
  EXPECT_EQ(repo.get(failed)->error, "coherence below floor");

  EXPECT_EQ(repo.count(), 2);
  const auto listed = repo.list({10, 0});
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].id, failed);  // newest first
}

TEST_P(IdentificationRepositoryTest, TransitionsAreGuarded) {
  Archive archive(private_url());
  auto& repo = archive.identifications();
  const auto id = repo.insert({"{}", "t0", "carol"});
  EXPECT_THROW(repo.complete(id, {"t1", "{}", "{}", {}}), Conflict);  // not running yet
  repo.mark_running(id, "t1");
  EXPECT_THROW(repo.mark_running(id, "t2"), Conflict);
  repo.complete(id, {"t3", "{}", "{}", {}});
  EXPECT_THROW(repo.fail(id, "t4", "late"), Conflict);
  EXPECT_EQ(repo.get(id)->status, IdentificationStatus::kCompleted);
  EXPECT_THROW(repo.mark_running(id + 100, "t"), NotFound);
}

TEST_P(IdentificationRepositoryTest, CompleteIsAtomic) {
  Archive archive(private_url());
  auto& repo = archive.identifications();
  const auto id = repo.insert({"{}", "t0", "carol"});
  repo.mark_running(id, "t1");
  IdentificationResult result{"t2", R"({"area_m2":1})", "{}", {}};
  result.spectra.real["freq_hz"] = {1.0};
  result.spectra.complex["freq_hz"] = {{1.0, 2.0}};  // same name twice: primary key violation
  EXPECT_THROW(repo.complete(id, result), ConstraintError);
  const auto rec = repo.get(id);
  EXPECT_EQ(rec->status, IdentificationStatus::kRunning);
  EXPECT_FALSE(rec->hydraulics.has_value());
  EXPECT_FALSE(rec->finished_at.has_value());
  const auto spectra = repo.get_spectra(id);
  EXPECT_TRUE(spectra.real.empty());
  EXPECT_TRUE(spectra.complex.empty());
}

TEST_P(IdentificationRepositoryTest, ApprovalSupersedesAndKeepsHistory) {
  Archive archive(private_url());
  auto& repo = archive.identifications();
  EXPECT_FALSE(repo.approved_id().has_value());
  const auto first = testing::completed_identification(repo, "2026-12-14T09:05:00.000Z");
  const auto second = testing::completed_identification(repo, "2026-12-14T10:05:00.000Z");

  const auto approved = repo.approve(first, "erin", "2026-12-14T11:00:00.000Z");
  EXPECT_TRUE(approved.approved);
  EXPECT_EQ(repo.approved_id(), first);

  repo.approve(second, "frank", "2026-12-14T12:00:00.000Z");
  EXPECT_EQ(repo.approved_id(), second);
  EXPECT_FALSE(repo.get(first)->approved);
  EXPECT_TRUE(repo.get(second)->approved);

  const auto history_first = repo.approvals(first);
  ASSERT_EQ(history_first.size(), 1u);
  EXPECT_EQ(history_first[0].approved_by, "erin");
  EXPECT_EQ(history_first[0].approved_at, "2026-12-14T11:00:00.000Z");
  EXPECT_EQ(history_first[0].superseded_at, "2026-12-14T12:00:00.000Z");
  const auto history_second = repo.approvals(second);
  ASSERT_EQ(history_second.size(), 1u);
  EXPECT_EQ(history_second[0].approved_by, "frank");
  EXPECT_FALSE(history_second[0].superseded_at.has_value());

  // Approving the first again supersedes the second; the first now has two approvals.
  repo.approve(first, "erin", "2026-12-14T13:00:00.000Z");
  EXPECT_EQ(repo.approved_id(), first);
  EXPECT_EQ(repo.approvals(first).size(), 2u);
  EXPECT_EQ(repo.approvals(second)[0].superseded_at, "2026-12-14T13:00:00.000Z");
  // Re-approving the current one changes nothing.
  repo.approve(first, "erin", "2026-12-14T14:00:00.000Z");
  EXPECT_EQ(repo.approval_history().size(), 3u);
}

TEST_P(IdentificationRepositoryTest, OnlyCompletedCanBeApproved) {
  Archive archive(private_url());
  auto& repo = archive.identifications();
  const auto queued = repo.insert({"{}", "t0", "carol"});
  EXPECT_THROW(repo.approve(queued, "erin", "t1"), Conflict);
  repo.fail(queued, "t2", "broken");
  EXPECT_THROW(repo.approve(queued, "erin", "t3"), Conflict);
  EXPECT_THROW(repo.approve(queued + 1, "erin", "t3"), NotFound);
  EXPECT_FALSE(repo.approved_id().has_value());
  EXPECT_TRUE(repo.approval_history().empty());
}

}  // namespace
}  // namespace shakelab::storage

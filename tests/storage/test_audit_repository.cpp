// Audit log: append and list newest first, filtered by actor.

#include <gtest/gtest.h>

#include "storage/archive.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class AuditRepositoryTest : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(AuditRepositoryTest);

TEST_P(AuditRepositoryTest, AppendAndList) {
  Archive archive(private_url());
  auto& audit = archive.audit();
  const AuditEntry first{
      0, "2026-12-14T10:00:00.000Z", "alice", "operator", "POST /api/v1/specs", "specs/1", 201, ""};
  const AuditEntry second{0,        "2026-12-14T10:01:00.000Z", "bob",
                          "viewer", "POST /api/v1/runs",        "runs",
                          403,      "role operator required"};
  const AuditEntry third{0,
                         "2026-12-14T10:02:00.000Z",
                         "alice",
                         "operator",
                         "POST /api/v1/runs/3/abort",
                         "runs/3",
                         202,
                         "operator abort"};
  const auto id1 = audit.append(first);
  audit.append(second);
  const auto id3 = audit.append(third);
  EXPECT_LT(id1, id3);

  EXPECT_EQ(audit.count(), 3);
  const auto all = audit.list({10, 0});
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].id, id3);
  EXPECT_EQ(all[0].at, third.at);
  EXPECT_EQ(all[0].action, third.action);
  EXPECT_EQ(all[0].target, third.target);
  EXPECT_EQ(all[0].outcome, 202);
  EXPECT_EQ(all[0].detail, third.detail);
  EXPECT_EQ(all[1].actor, "bob");
  EXPECT_EQ(all[1].role, "viewer");
  EXPECT_EQ(all[1].outcome, 403);

  const AuditFilter alice{"alice"};
  EXPECT_EQ(audit.count(alice), 2);
  const auto of_alice = audit.list({1, 1}, alice);
  ASSERT_EQ(of_alice.size(), 1u);
  EXPECT_EQ(of_alice[0].id, id1);
}

}  // namespace
}  // namespace shakelab::storage

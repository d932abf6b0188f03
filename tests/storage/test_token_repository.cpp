// API tokens: stored hashes only, candidates by prefix, revocation.

#include <gtest/gtest.h>

#include <string>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class TokenRepositoryTest : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(TokenRepositoryTest);

std::string hash_of(char c) { return std::string(64, c); }

TEST_P(TokenRepositoryTest, InsertListFindRevoke) {
  Archive archive(private_url());
  auto& tokens = archive.tokens();
  EXPECT_EQ(tokens.count_active(), 0);
  const auto eng = tokens.insert({"first-start", Role::kEngineer, hash_of('a'), "t0"});
  const auto view = tokens.insert({"monitor", Role::kViewer, "ab" + std::string(62, '0'), "t1"});
  EXPECT_EQ(tokens.count_active(), 2);

  const auto all = tokens.list();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, eng);
  EXPECT_EQ(all[0].name, "first-start");
  EXPECT_EQ(all[0].role, Role::kEngineer);
  EXPECT_EQ(all[0].hash_hex, hash_of('a'));
  EXPECT_EQ(all[0].created_at, "t0");
  EXPECT_FALSE(all[0].revoked_at.has_value());

  EXPECT_EQ(tokens.find_candidates().size(), 2u);
  EXPECT_EQ(tokens.find_candidates("a").size(), 2u);
  const auto ab = tokens.find_candidates("ab");
  ASSERT_EQ(ab.size(), 1u);
  EXPECT_EQ(ab[0].id, view);
  EXPECT_TRUE(tokens.find_candidates("b").empty());

  EXPECT_TRUE(tokens.revoke(view, "t2"));
  EXPECT_FALSE(tokens.revoke(view, "t3"));
  EXPECT_TRUE(tokens.find_candidates("ab").empty());
  EXPECT_EQ(tokens.count_active(), 1);
  EXPECT_EQ(tokens.list()[1].revoked_at, "t2");
}

TEST_P(TokenRepositoryTest, LastUseIsRecordedAndFoundById) {
  Archive archive(private_url());
  auto& tokens = archive.tokens();
  const auto id = tokens.insert({"bot", Role::kOperator, hash_of('c'), "t0"});
  ASSERT_TRUE(tokens.find(id).has_value());
  EXPECT_FALSE(tokens.find(id)->last_used_at.has_value());
  EXPECT_TRUE(tokens.touch(id, "2026-12-15T09:00:00.000Z"));
  EXPECT_EQ(tokens.find(id)->last_used_at, "2026-12-15T09:00:00.000Z");
  EXPECT_EQ(tokens.list()[0].last_used_at, "2026-12-15T09:00:00.000Z");
  EXPECT_EQ(tokens.find_candidates()[0].last_used_at, "2026-12-15T09:00:00.000Z");
  EXPECT_FALSE(tokens.touch(id + 1, "t"));
  EXPECT_FALSE(tokens.find(id + 1).has_value());
  EXPECT_TRUE(tokens.revoke(id, "t1"));
  EXPECT_EQ(tokens.find(id)->revoked_at, "t1");  // still found: listings show revoked tokens
}

TEST_P(TokenRepositoryTest, RejectsBadAndDuplicateHashes) {
  Archive archive(private_url());
  auto& tokens = archive.tokens();
  EXPECT_THROW(tokens.insert({"short", Role::kViewer, "abc", "t"}), std::invalid_argument);
  EXPECT_THROW(tokens.insert({"upper", Role::kViewer, hash_of('A'), "t"}), std::invalid_argument);
  EXPECT_THROW(tokens.find_candidates("xyz"), std::invalid_argument);
  tokens.insert({"one", Role::kOperator, hash_of('1'), "t"});
  EXPECT_THROW(tokens.insert({"two", Role::kOperator, hash_of('1'), "t"}), ConstraintError);
  EXPECT_EQ(tokens.list().size(), 1u);
  EXPECT_EQ(parse_role("engineer"), Role::kEngineer);
  EXPECT_THROW(parse_role("admin"), std::invalid_argument);
}

}  // namespace
}  // namespace shakelab::storage

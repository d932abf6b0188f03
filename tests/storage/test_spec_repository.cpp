// Specs: round trip, newest-first pagination with count, summary listing without documents,
// and deletion refused while a run references the spec.

#include <gtest/gtest.h>

#include "storage/archive.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class SpecRepositoryTest : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(SpecRepositoryTest);

TEST_P(SpecRepositoryTest, RoundTrip) {
  Archive archive(private_url());
  const NewSpec spec = testing::sample_spec("sweep-1");
  const auto id = archive.specs().insert(spec);
  EXPECT_GT(id, 0);
  const auto got = archive.specs().get(id);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->id, id);
  EXPECT_EQ(got->name, spec.name);
  EXPECT_EQ(got->created_at, spec.created_at);
  EXPECT_EQ(got->created_by, spec.created_by);
  EXPECT_EQ(got->reference_kind, spec.reference_kind);
  EXPECT_EQ(got->controller_kind, spec.controller_kind);
  EXPECT_EQ(got->document, spec.document);
  EXPECT_EQ(got->summary, spec.summary);
  EXPECT_FALSE(archive.specs().get(id + 1).has_value());
}

TEST_P(SpecRepositoryTest, ListsNewestFirstWithPaginationAndCount) {
  Archive archive(private_url());
  for (int i = 0; i < 5; ++i)
    archive.specs().insert(testing::sample_spec(std::string("s").append(std::to_string(i))));
  EXPECT_EQ(archive.specs().count(), 5);
  const auto page = archive.specs().list({2, 1});
  ASSERT_EQ(page.size(), 2u);
  EXPECT_EQ(page[0].name, "s3");
  EXPECT_EQ(page[1].name, "s2");
  EXPECT_FALSE(page[0].document.empty());
  EXPECT_EQ(archive.specs().list({10, 4}).size(), 1u);
  EXPECT_TRUE(archive.specs().list({10, 5}).empty());

  const auto summaries = archive.specs().list({10, 0}, SpecFields::kSummary);
  ASSERT_EQ(summaries.size(), 5u);
  EXPECT_TRUE(summaries[0].document.empty());
  EXPECT_EQ(summaries[0].summary, R"({"duration_s":20})");

  EXPECT_THROW(archive.specs().list({-1, 0}), std::invalid_argument);
}

TEST_P(SpecRepositoryTest, DeleteRefusedWhileARunUsesIt) {
  Archive archive(private_url());
  const auto used = archive.specs().insert(testing::sample_spec("used"));
  const auto unused = archive.specs().insert(testing::sample_spec("unused"));
  archive.runs().insert(testing::sample_run(used));

  EXPECT_EQ(archive.specs().remove(used), DeleteResult::kInUse);
  EXPECT_TRUE(archive.specs().get(used).has_value());
  EXPECT_EQ(archive.specs().remove(unused), DeleteResult::kDeleted);
  EXPECT_FALSE(archive.specs().get(unused).has_value());
  EXPECT_EQ(archive.specs().remove(unused), DeleteResult::kNotFound);
  EXPECT_EQ(archive.specs().count(), 1);
}

}  // namespace
}  // namespace shakelab::storage

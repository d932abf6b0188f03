// Hub client bookkeeping: broadcasts reach every client, removed or destroyed clients get no
// more frames, and frames are built only while someone listens.
#include <gtest/gtest.h>

#include <vector>

#include "fake_client.hpp"
#include "server/telemetry/hub.hpp"

namespace shakelab::server::telemetry {
namespace {

using testing::FakeClient;
using testing::indexed_sample;

std::vector<Sample> one_frame() {
  std::vector<Sample> v;
  for (std::size_t i = 0; i < 400; ++i) v.push_back(indexed_sample(i, 1e-4));
  return v;
}

TEST(HubClients, BroadcastReachesEveryClient) {
  Hub hub(HubSettings{});
  std::vector<std::shared_ptr<FakeClient>> cs;
  for (int i = 0; i < 20; ++i) cs.push_back(std::make_shared<FakeClient>(1000.0));
  for (const auto& c : cs) hub.add(c);
  EXPECT_EQ(hub.client_count(), 20u);
  hub.broadcast(R"({"type":"state","state":"running"})");
  for (const auto& c : cs) {
    ASSERT_EQ(c->messages.size(), 1u);
    EXPECT_EQ(*c->messages[0], R"({"type":"state","state":"running"})");
    EXPECT_EQ(c->messages[0].get(), cs[0]->messages[0].get());  // one copy for all
  }
}

TEST(HubClients, RemovedAndDestroyedClientsGetNothingMore) {
  Hub hub(HubSettings{});
  auto stays = std::make_shared<FakeClient>(1000.0);
  auto leaves = std::make_shared<FakeClient>(1000.0);
  auto dies = std::make_shared<FakeClient>(1000.0);
  hub.add(stays);
  hub.add(leaves);
  hub.add(dies);
  const auto s = one_frame();
  hub.push(s.data(), s.size(), rt::JobKind::kRun, 1);
  hub.remove(leaves.get());
  std::weak_ptr<FakeClient> dead = dies;
  dies.reset();  // the hub holds clients weakly: a closed session just goes away
  EXPECT_TRUE(dead.expired());
  hub.push(s.data(), s.size(), rt::JobKind::kRun, 1);
  hub.broadcast("{}");
  EXPECT_EQ(stays->frames.size(), 2u);
  EXPECT_EQ(stays->messages.size(), 1u);
  EXPECT_EQ(leaves->frames.size(), 1u);
  EXPECT_TRUE(leaves->messages.empty());
  hub.remove(nullptr);  // prunes expired entries
  EXPECT_EQ(hub.client_count(), 1u);
}

TEST(HubClients, NoFrameIsBuiltWithoutClientsButSequenceAdvances) {
  Hub hub(HubSettings{});
  const auto s = one_frame();
  hub.push(s.data(), s.size(), rt::JobKind::kRun, 1);
  EXPECT_EQ(hub.frames_built(), 0u);
  auto late = std::make_shared<FakeClient>(1000.0);
  hub.add(late);
  hub.push(s.data(), s.size(), rt::JobKind::kRun, 1);
  ASSERT_EQ(late->frames.size(), 1u);
  // seq counts frame periods of loop time, so a late joiner's first seq says what it missed.
  EXPECT_EQ(late->parsed_frames()[0]["seq"], 1);
  EXPECT_EQ(late->parsed_frames()[0]["first_index"], 40);  // 400 loop samples / factor 10
}

}  // namespace
}  // namespace shakelab::server::telemetry

#include "engine/rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <thread>

namespace shakelab::rt {
namespace {

TEST(SpscRing, RoundsCapacityUpToAPowerOfTwo) {
  EXPECT_EQ(SpscRing<int>(1).capacity(), 1u);
  EXPECT_EQ(SpscRing<int>(5).capacity(), 8u);
  EXPECT_EQ(SpscRing<int>(10000).capacity(), 16384u);
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
}

TEST(SpscRing, FifoOrderFullAndEmpty) {
  SpscRing<int> r(4);
  int v = -1;
  EXPECT_FALSE(r.try_pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.try_push(i));
  EXPECT_FALSE(r.try_push(99)) << "a full ring refuses, never overwrites";
  EXPECT_EQ(r.size_approx(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.try_pop(v));
  // Wrap-around: indices keep growing past the capacity.
  for (int round = 0; round < 10; ++round) {
    EXPECT_TRUE(r.try_push(round));
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, round);
  }
}

TEST(SpscRing, BulkPopTakesAtMostWhatIsQueued) {
  SpscRing<int> r(8);
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(r.try_push(i));
  int out[8] = {};
  EXPECT_EQ(r.pop_bulk(out, 4), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out[i], i);
  for (int i = 6; i < 10; ++i) ASSERT_TRUE(r.try_push(i));  // wraps
  EXPECT_EQ(r.pop_bulk(out, 8), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(out[i], i + 4);
  EXPECT_EQ(r.pop_bulk(out, 8), 0u);
}

struct Item {
  std::uint64_t seq;
  std::uint64_t check;  // derived from seq: a torn or stale slot shows up as a mismatch
};

// Two threads, a small ring so that it is full and empty often: every item arrives once, in
// order, intact. Run under ThreadSanitizer as well (SHAKELAB_TSAN).
TEST(SpscRing, TwoThreadStressKeepsOrderAndContent) {
  constexpr std::uint64_t kItems = 300'000;
  SpscRing<Item> r(64);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      if (r.try_push(Item{i, i * 2654435761u ^ 0x5bd1e995u})) ++i;
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t bad = 0;
  Item buf[16];
  while (expected < kItems) {
    Item it{};
    if ((expected & 1) == 0) {
      const std::size_t n = r.pop_bulk(buf, 16);
      for (std::size_t k = 0; k < n; ++k) {
        if (buf[k].seq != expected || buf[k].check != (expected * 2654435761u ^ 0x5bd1e995u)) ++bad;
        ++expected;
      }
    } else if (r.try_pop(it)) {
      if (it.seq != expected || it.check != (expected * 2654435761u ^ 0x5bd1e995u)) ++bad;
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(expected, kItems);
  EXPECT_TRUE(r.empty_approx());
}

}  // namespace
}  // namespace shakelab::rt

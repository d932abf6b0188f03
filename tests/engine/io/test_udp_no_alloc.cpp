// Zero heap allocations in UdpPlant's cycle, in both session modes: the global operator
// new/delete of this executable count (as tests/engine/rt/test_no_alloc does) while the test
// thread runs 10,000 write/advance/read cycles and the emulator answers on its own thread.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "io_test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept {
  if (p != nullptr && g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }

namespace shakelab::io {
namespace {

long count_cycles(proto::SessionMode mode) {
  testing::FaultyUnit unit(testing::unit_config({true, 3}));
  UdpPlant plant(testing::plant_config(unit.port(), mode));
  plant.connect();
  plant.reset();
  g_allocations = 0;
  g_counting = true;
  double x = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const Measurements m = plant.read();
    x += m.x_m;
    plant.write(0.2 * std::sin(k * 1e-3));
    plant.advance();
  }
  const LinkFigures l = plant.link_figures();  // the figures' snapshot too
  g_counting = false;
  EXPECT_EQ(l.cycles, 10000u);
  EXPECT_TRUE(std::isfinite(x) || mode == proto::SessionMode::kRealtime);
  return g_allocations.load();
}

TEST(UdpNoAlloc, LockstepCycles) { EXPECT_EQ(count_cycles(proto::SessionMode::kLockstep), 0); }

TEST(UdpNoAlloc, RealtimeCycles) { EXPECT_EQ(count_cycles(proto::SessionMode::kRealtime), 0); }

}  // namespace
}  // namespace shakelab::io

// Zero heap allocations in UdpPlant's cycle, in both session modes: the global operator
// new/delete of this executable count (tests/engine/counting_new.hpp) while the test
// thread runs 10,000 write/advance/read cycles and the emulator answers on its own thread.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "../counting_new.hpp"
#include "io_test_support.hpp"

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

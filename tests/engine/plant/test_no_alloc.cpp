// A plant step allocates nothing: global operator new is replaced in this executable and
// counted while SimulatedPlant runs cycles (noise on, normal operation and at the end stop,
// where the integrator substeps) and while the pure step() runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace shakelab::io {
namespace {

TEST(PlantNoAlloc, CounterSeesAllocations) {
  // The counter is live: a vector allocation registers (guards against a silent no-op).
  const long before = g_allocations.load();
  auto* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(PlantNoAlloc, SimulatedPlantCyclesAllocateNothing) {
  SimulatedPlant plant(plant::PlantParams{}, {true, 17});  // construction may allocate
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int i = 0; i < 5000; ++i) {  // normal operation
    plant.write(0.05 * ((i / 50) % 2 ? 1.0 : -1.0));
    plant.advance();
    sink += plant.read().a_m_s2;
  }
  for (int i = 0; i < 3000; ++i) {  // into the end stop: substeps, buffer, clamps
    plant.write(10.0);
    plant.advance();
    sink += plant.read().p1_pa;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(PlantNoAlloc, PureStepAllocatesNothing) {
  const plant::PlantModel m = plant::make_plant_model(plant::PlantParams{});
  plant::PlantState s = plant::rest_state(m);
  const long before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) plant::step(m, s, 0.5);
  const plant::PlantStateDerivative d = plant::derivative(m, s, 0.1);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(d.p1_pa));
}

}  // namespace
}  // namespace shakelab::io

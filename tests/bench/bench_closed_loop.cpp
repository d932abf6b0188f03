// One 20 s closed-loop run (FL + TVC, paper and improved variants) on the simulated plant: CPU
// time of the whole run (plant + controller, 200,000 cycles), and of the controller's update
// alone. Every configuration runs twice: with the plant of 830f2a4 (plant:0, the frozen
// baseline of tests/engine/plant/baseline_plant.hpp) and with the engine's (plant:1); the
// closing table gives both and their ratio.
// Goals (issue 17): a 20 s run <= 18 ms noise off, <= 20 ms noise on, >= 1.5x the baseline.
// The drive comes from the analytical IF and the FL uses the true hydraulic parameters:
// identification is not what is measured here.
#include <benchmark/benchmark.h>

#include <string>

#include "../engine/plant/baseline_plant.hpp"
#include "bench_support.hpp"
#include "engine/control/complementary_filter.hpp"
#include "closed_loop_setup.hpp"
#include "engine/io/simulated_plant.hpp"

namespace {
using namespace shakelab;

template <class Plant>
void run_20s(benchmark::State& state, Plant& plant) {
  const bench::ClosedLoopSetup& s = bench::closed_loop_setup();
  control::FlTvcController c(s.fl, s.options(state.range(1) != 0));
  control::ComplementaryVelocityFilter velocity(s.pp.dt_s, 2.0);
  for (auto _ : state) {
    plant.reset();
    c.reset();
    velocity.reset();
    for (const auto& sp : s.sp) {
      const io::Measurements m = plant.read();
      plant.write(c.update(m, velocity.update(m.x_m, m.a_m_s2), sp));
      plant.advance();
    }
    benchmark::DoNotOptimize(plant.read().a_m_s2);
  }
  state.counters["cycles"] = static_cast<double>(s.sp.size());
  state.SetLabel(std::string(state.range(0) ? "noise on" : "noise off") +
                 (state.range(1) ? ", improved" : ", paper") +
                 (state.range(2) ? "" : ", baseline plant"));
}

void BM_ClosedLoop20s(benchmark::State& state) {
  const bench::ClosedLoopSetup& s = bench::closed_loop_setup();
  const bool noise = state.range(0) != 0;
  if (state.range(2) != 0) {
    io::SimulatedPlant plant(s.pp, {noise, 7});
    run_20s(state, plant);
  } else {
    plant::baseline::SimulatedPlant plant(s.pp, noise, 7);
    run_20s(state, plant);
  }
}
BENCHMARK(BM_ClosedLoop20s)
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})
    ->ArgNames({"noise", "improved", "plant"})
    ->Unit(benchmark::kMillisecond);

void BM_ControllerUpdate(benchmark::State& state) {
  const bench::ClosedLoopSetup& s = bench::closed_loop_setup();
  control::FlTvcController c(s.fl, s.options(state.range(0) != 0));
  io::Measurements m;
  m.p1_pa = 15e6;
  m.p2_pa = 13e6;
  std::size_t i = 0;
  for (auto _ : state) {
    m.x_m = 1e-3 * static_cast<double>(i % 7);
    benchmark::DoNotOptimize(c.update(m, 0.01, s.sp[i]));
    i = (i + 1) % s.sp.size();
  }
  state.SetLabel(state.range(0) ? "improved" : "paper");
}
BENCHMARK(BM_ControllerUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);

}  // namespace

int main(int argc, char** argv) { return shakelab::bench::run_main(argc, argv); }

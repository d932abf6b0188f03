// Plant step cost: ns per SimulatedPlant cycle (write + advance + read), and a whole 20 s run
// (200,000 steps at dt = 1e-4 s) reported as simulated seconds per wall second. Noise on/off.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace {

using shakelab::io::NoiseSettings;
using shakelab::io::SimulatedPlant;

// A broadband-ish command: a few sines summing to ~0.3 V (cheap to evaluate: a recurrence).
struct Command {
  double c = 1.0, s = 0.0, c2 = 1.0, s2 = 0.0;
  double cw, sw, cw2, sw2;
  Command() {
    const double w = 2 * std::numbers::pi * 7.0 * 1e-4, w2 = 2 * std::numbers::pi * 43.0 * 1e-4;
    cw = std::cos(w), sw = std::sin(w), cw2 = std::cos(w2), sw2 = std::sin(w2);
  }
  double next() {
    const double cn = c * cw - s * sw, sn = s * cw + c * sw;
    c = cn, s = sn;
    const double cn2 = c2 * cw2 - s2 * sw2, sn2 = s2 * cw2 + c2 * sw2;
    c2 = cn2, s2 = sn2;
    return 0.2 * s + 0.1 * s2;
  }
};

void BM_PlantCycle(benchmark::State& state) {
  SimulatedPlant plant(shakelab::plant::PlantParams{}, NoiseSettings{state.range(0) != 0, 1});
  Command cmd;
  long n = 0;
  for (auto _ : state) {
    plant.write(cmd.next());
    plant.advance();
    benchmark::DoNotOptimize(plant.read());
    if (++n == 150000) {  // stay inside the stroke: restart before any drift matters
      state.PauseTiming();
      plant.reset();
      n = 0;
      state.ResumeTiming();
    }
  }
  state.SetLabel(state.range(0) ? "noise on" : "noise off");
}
BENCHMARK(BM_PlantCycle)->Arg(0)->Arg(1);

void BM_PlantRun20s(benchmark::State& state) {
  SimulatedPlant plant(shakelab::plant::PlantParams{}, NoiseSettings{state.range(0) != 0, 1});
  constexpr int kSteps = 200000;
  for (auto _ : state) {
    plant.reset();
    Command cmd;
    double sink = 0.0;
    for (int i = 0; i < kSteps; ++i) {
      plant.write(cmd.next());
      plant.advance();
      sink += plant.read().a_m_s2;
    }
    benchmark::DoNotOptimize(sink);
  }
  // items = simulated seconds: items_per_second is simulated seconds per wall second.
  state.SetItemsProcessed(state.iterations() * 20);
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSteps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) ? "noise on" : "noise off");
}
BENCHMARK(BM_PlantRun20s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_PureStep(benchmark::State& state) {
  const auto m = shakelab::plant::make_plant_model(shakelab::plant::PlantParams{});
  auto s = shakelab::plant::rest_state(m);
  Command cmd;
  long n = 0;
  for (auto _ : state) {
    shakelab::plant::step(m, s, cmd.next());
    benchmark::DoNotOptimize(s);
    if (++n == 150000) {
      s = shakelab::plant::rest_state(m);
      n = 0;
    }
  }
}
BENCHMARK(BM_PureStep);

}  // namespace

BENCHMARK_MAIN();

// Plant step cost: ns per SimulatedPlant cycle (write + advance + read), a whole 20 s run
// (200,000 steps at dt = 1e-4 s) reported as simulated seconds per second, and the pure step.
// Noise on/off; each with the plant of 830f2a4 (plant:0, tests/engine/plant/baseline_plant.hpp)
// and the engine's (plant:1), compared in the closing table.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "../engine/plant/baseline_plant.hpp"
#include "bench_support.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/plant/dynamics.hpp"

namespace {

using shakelab::io::NoiseSettings;
using shakelab::io::SimulatedPlant;
using BaselinePlant = shakelab::plant::baseline::SimulatedPlant;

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

template <class Plant>
void plant_cycle(benchmark::State& state, Plant& plant) {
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

void BM_PlantCycle(benchmark::State& state) {
  const bool noise = state.range(0) != 0;
  if (state.range(1) != 0) {
    SimulatedPlant plant(shakelab::plant::PlantParams{}, NoiseSettings{noise, 1});
    plant_cycle(state, plant);
  } else {
    BaselinePlant plant(shakelab::plant::PlantParams{}, noise, 1);
    plant_cycle(state, plant);
  }
}
BENCHMARK(BM_PlantCycle)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"noise", "plant"});

template <class Plant>
void plant_run(benchmark::State& state, Plant& plant) {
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
  // items = simulated seconds: items_per_second is simulated seconds per second.
  state.SetItemsProcessed(state.iterations() * 20);
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSteps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) ? "noise on" : "noise off");
}

void BM_PlantRun20s(benchmark::State& state) {
  const bool noise = state.range(0) != 0;
  if (state.range(1) != 0) {
    SimulatedPlant plant(shakelab::plant::PlantParams{}, NoiseSettings{noise, 1});
    plant_run(state, plant);
  } else {
    BaselinePlant plant(shakelab::plant::PlantParams{}, noise, 1);
    plant_run(state, plant);
  }
}
BENCHMARK(BM_PlantRun20s)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"noise", "plant"})
    ->Unit(benchmark::kMillisecond);

// The pure physics step with the FSAL derivative, as SimulatedPlant::advance() calls it.
void BM_PureStep(benchmark::State& state) {
  namespace pl = shakelab::plant;
  const auto m = pl::make_plant_model(pl::PlantParams{});
  auto s = pl::rest_state(m);
  auto d = pl::baseline::derivative(m, s, 0.0);
  const bool engine = state.range(0) != 0;
  Command cmd;
  long n = 0;
  for (auto _ : state) {
    if (engine) {
      pl::step(m, s, cmd.next(), d);
    } else {
      pl::baseline::step(m, s, cmd.next(), d);
    }
    benchmark::DoNotOptimize(s);
    if (++n == 150000) {
      s = pl::rest_state(m);
      d = pl::baseline::derivative(m, s, 0.0);
      n = 0;
    }
  }
}
BENCHMARK(BM_PureStep)->Arg(0)->Arg(1)->ArgName("plant");

}  // namespace

int main(int argc, char** argv) { return shakelab::bench::run_main(argc, argv); }

// Identification wall time: the paper's 16 blocks x 20 s at dt = 1e-4 s (3.2 M plant cycles)
// recorded on the simulated plant, then post-processed (hydraulic LS + spectra + IF).
// Goal: under 1 s in total.
#include <benchmark/benchmark.h>

#include "engine/io/simulated_plant.hpp"
#include "engine/sysid/identification.hpp"

namespace {

using namespace shakelab;

void BM_IdentificationRecord(benchmark::State& state) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {state.range(0) != 0, 3});
  const sysid::IdentificationSettings s;
  for (auto _ : state) {
    auto rec = sysid::record_identification(plant, s);
    benchmark::DoNotOptimize(rec.a_m_s2.data());
  }
}

void BM_IdentificationPostProcess(benchmark::State& state) {
  const plant::PlantParams p;
  const bool noisy = state.range(0) != 0;
  io::SimulatedPlant plant(p, {noisy, 3});
  sysid::IdentificationSettings s;
  if (noisy) s.estimator = sysid::Estimator::kHv;
  sysid::HydraulicLsOptions ls;
  ls.lowpass_hz = noisy ? 50.0 : 0.0;
  const auto rec = sysid::record_identification(plant, s);
  for (auto _ : state) {
    auto res = sysid::identify_from_record(rec, s, p, ls);
    benchmark::DoNotOptimize(res.response.af.data());
  }
}

void BM_IdentificationTotal(benchmark::State& state) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p);
  const sysid::IdentificationSettings s;
  for (auto _ : state) {
    auto res = sysid::identify(plant, s, p);
    benchmark::DoNotOptimize(res.response.af.data());
  }
}

}  // namespace

BENCHMARK(BM_IdentificationRecord)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_IdentificationPostProcess)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_IdentificationTotal)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();

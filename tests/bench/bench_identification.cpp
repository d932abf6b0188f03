// Identification wall time: the paper's 16 blocks x 20 s at dt = 1e-4 s (3.2 M plant cycles)
// recorded on the simulated plant, then post-processed (hydraulic LS + spectra + IF).
// Goals (issue 17): 16 x 20 s in <= 0.5 s noise-free and <= 0.8 s noisy, both cores.
//
// Post-processing runs on two lanes (sysid/two_lanes.hpp, lanes:2) and, as the baseline, on
// the calling thread alone (sysid::SerialBlocks, lanes:1: the serial code, the same results bit
// for bit); the closing table gives both and their ratio in wall time (two threads: CPU time
// of the benchmark's thread says nothing). Every benchmark first runs one identification that
// is not timed: a process's first one takes longer than the later ones (the cause is not
// established; the record's ~180 MB are faulted in on every run, not only the first), and
// BM_FirstIdentification reports that cold figure on its own (it runs first).
#include <benchmark/benchmark.h>

#include <chrono>
#include <optional>

#include "bench_support.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/sysid/identification.hpp"
#include "engine/sysid/two_lanes.hpp"

namespace {

using namespace shakelab;

struct Case {
  plant::PlantParams p;
  sysid::IdentificationSettings s;
  sysid::HydraulicLsOptions ls;
  bool noisy;
  explicit Case(bool noise) : noisy(noise) {
    if (noisy) s.estimator = sysid::Estimator::kHv;
    ls.lowpass_hz = noisy ? 50.0 : 0.0;
  }
};

// One untimed identification per process, before the first timed one.
void warm_up() {
  static const bool done = [] {
    const Case c(false);
    io::SimulatedPlant plant(c.p, {false, 3});
    auto res = sysid::identify(plant, c.s, c.p, c.ls);
    benchmark::DoNotOptimize(res.response.af.data());
    return true;
  }();
  (void)done;
}

void BM_FirstIdentification(benchmark::State& state) {
  const Case c(false);
  for (auto _ : state) {
    io::SimulatedPlant plant(c.p, {false, 3});
    auto res = sysid::identify(plant, c.s, c.p, c.ls);
    benchmark::DoNotOptimize(res.response.af.data());
  }
  state.SetLabel("cold: the process's first, noise-free (later runs are warm)");
}

void BM_IdentificationRecord(benchmark::State& state) {
  warm_up();
  const Case c(state.range(0) != 0);
  io::SimulatedPlant plant(c.p, {c.noisy, 3});
  for (auto _ : state) {
    auto rec = sysid::record_identification(plant, c.s);
    benchmark::DoNotOptimize(rec.a_m_s2.data());
  }
}

void BM_IdentificationPostProcess(benchmark::State& state) {
  warm_up();
  const Case c(state.range(0) != 0);
  io::SimulatedPlant plant(c.p, {c.noisy, 3});
  const auto rec = sysid::record_identification(plant, c.s);
  std::optional<sysid::SerialBlocks> serial;
  if (state.range(1) == 1) serial.emplace();
  for (auto _ : state) {
    auto res = sysid::identify_from_record(rec, c.s, c.p, c.ls);
    benchmark::DoNotOptimize(res.response.af.data());
  }
}

void BM_IdentificationTotal(benchmark::State& state) {
  warm_up();
  const Case c(state.range(0) != 0);
  io::SimulatedPlant plant(c.p, {c.noisy, 3});
  std::optional<sysid::SerialBlocks> serial;
  if (state.range(1) == 1) serial.emplace();
  for (auto _ : state) {
    auto res = sysid::identify(plant, c.s, c.p, c.ls);
    benchmark::DoNotOptimize(res.response.af.data());
  }
}

}  // namespace

BENCHMARK(BM_FirstIdentification)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_IdentificationRecord)
    ->ArgNames({"noise"})
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();
BENCHMARK(BM_IdentificationPostProcess)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"noise", "lanes"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();
BENCHMARK(BM_IdentificationTotal)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"noise", "lanes"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();

int main(int argc, char** argv) { return shakelab::bench::run_main(argc, argv, 1); }

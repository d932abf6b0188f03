// The workload tests/bench/callgrind_counts.sh counts instructions of: a whole 20 s FL+TVC run
// executed by the loop's cycle code (rt::JobRunner::step: plant.read, controller, interlocks,
// plant.write, recording, plant.advance), on the engine's SimulatedPlant or on the plant of
// 830f2a4 (tests/engine/plant/baseline_plant.hpp). Under callgrind only the cycles are
// instrumented (client requests around the loop); run natively it just runs them.
//
// Usage: bench_instructions [--plant engine|baseline] [--noise 0|1] [--variant paper|improved]
//                           [--cycles N]   (N <= 200000, default all)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "../engine/plant/baseline_plant.hpp"
#include "closed_loop_setup.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/rt/job_runner.hpp"

namespace {
using namespace shakelab;

// io::Plant over the frozen baseline, so that the same cycle code drives both plants.
class BaselineIoPlant final : public io::Plant {
 public:
  BaselineIoPlant(const plant::PlantParams& p, bool noise, std::uint64_t seed)
      : plant_(p, noise, seed) {}
  void reset() override { plant_.reset(); }
  [[nodiscard]] io::Measurements read() const noexcept override { return plant_.read(); }
  void write(double valve_v) noexcept override { plant_.write(valve_v); }
  void advance() noexcept override { plant_.advance(); }
  [[nodiscard]] double dt_s() const noexcept override { return plant_.model().dt_s; }
  [[nodiscard]] io::PlantKind kind() const noexcept override { return io::PlantKind::kSimulated; }

 private:
  plant::baseline::SimulatedPlant plant_;
};

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: bench_instructions [--plant engine|baseline] [--noise 0|1] "
               "[--variant paper|improved] [--cycles N]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  bool engine = true, noise = true, improved = true;
  long cycles = 200000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage();
    const std::string v = argv[++i];
    if (a == "--plant" && (v == "engine" || v == "baseline")) {
      engine = v == "engine";
    } else if (a == "--noise" && (v == "0" || v == "1")) {
      noise = v == "1";
    } else if (a == "--variant" && (v == "paper" || v == "improved")) {
      improved = v == "improved";
    } else if (a == "--cycles") {
      cycles = std::atol(v.c_str());
    } else {
      usage();
    }
  }
  const bench::ClosedLoopSetup& s = bench::closed_loop_setup();
  if (cycles < 1 || cycles > static_cast<long>(s.sp.size())) usage();

  std::unique_ptr<io::Plant> plant;
  if (engine) {
    plant = std::make_unique<io::SimulatedPlant>(s.pp, io::NoiseSettings{noise, 7});
  } else {
    plant = std::make_unique<BaselineIoPlant>(s.pp, noise, 7);
  }
  rt::Job job;
  job.id = 1;
  job.controller = std::make_unique<control::FlTvcController>(s.fl, s.options(improved));
  job.setpoints.assign(s.sp.begin(), s.sp.begin() + cycles);
  job.prepare(s.pp.dt_s, s.pp.hydraulic.end_stop_m());
  rt::JobRunner runner;
  if (!runner.begin(job, *plant)) {
    std::fprintf(stderr, "bench_instructions: the job was refused\n");
    return 1;
  }
  const rt::TelemetryOut out{};
  long executed = 0;
  CALLGRIND_START_INSTRUMENTATION;
  for (;;) {
    const rt::CycleReport r = runner.step(*plant, 0, out);
    ++executed;
    if (r.finished) break;
  }
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("cycles %ld plant %s noise %d variant %s status %s\n", executed,
              engine ? "engine" : "baseline", noise ? 1 : 0, improved ? "improved" : "paper",
              rt::to_string(job.status));
  return job.status == rt::JobStatus::kCompleted ? 0 : 1;
}

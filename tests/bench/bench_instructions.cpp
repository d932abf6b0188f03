// The workload tests/bench/callgrind_counts.sh counts instructions of: a whole 20 s FL+TVC run
// executed by the loop's cycle code (rt::JobRunner::step: plant.read, controller, interlocks,
// plant.write, recording, plant.advance), on the engine's SimulatedPlant or on the plant of
// 830f2a4 (tests/engine/plant/baseline_plant.hpp). Under callgrind only the cycles are
// instrumented (client requests around the loop); run natively it just runs them.
//
// Usage: bench_instructions [--plant engine|baseline] [--noise 0|1] [--variant paper|improved]
//                           [--job bare|service] [--cycles N]   (N <= 200000, default all)
//                           [--level SCALE] [--stroke M] [--abort-at CYCLE] [--checksum]
// --level scales the drive, --stroke sets the stroke interlock's limit (small enough, it trips
// on the braking range of the fading reference), --abort-at asks an
// operator abort at that cycle (the planned stop and centering run), --checksum prints an
// FNV-1a hash of the whole recording and the abort's figures: a change to the cycle's code
// that keeps it bit for bit keeps the hash.
// --job service (the default) is the job the service builds for an FL run (jobs/job_builder):
// a reference motion that a stop fades (so the stroke interlock's braking range is evaluated
// every cycle), stops through the force rate, and the spec's RMS abort (here 1 m/s^2, above
// what the run reaches). --job bare is the job of the figures before 2026-12-15 (none of those).
#include <algorithm>
#include <cstdint>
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
               "[--variant paper|improved] [--job bare|service] [--cycles N]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  bool engine = true, noise = true, improved = true, service = true;
  long cycles = 200000, abort_at = -1;
  double level = 1.0, stroke = 0.0;
  bool checksum = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--checksum") {
      checksum = true;
      continue;
    }
    if (i + 1 >= argc) usage();
    const std::string v = argv[++i];
    if (a == "--plant" && (v == "engine" || v == "baseline")) {
      engine = v == "engine";
    } else if (a == "--noise" && (v == "0" || v == "1")) {
      noise = v == "1";
    } else if (a == "--variant" && (v == "paper" || v == "improved")) {
      improved = v == "improved";
    } else if (a == "--job" && (v == "bare" || v == "service")) {
      service = v == "service";
    } else if (a == "--cycles") {
      cycles = std::atol(v.c_str());
    } else if (a == "--abort-at") {
      abort_at = std::atol(v.c_str());
    } else if (a == "--stroke") {
      stroke = std::atof(v.c_str());
    } else if (a == "--level") {
      level = std::atof(v.c_str());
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
  if (service) {
    job.has_reference_motion = true;
    job.stop_actuation = rt::StopActuation::kForceRate;
    job.limits.rms_abort_m_s2 = 1.0;
  }
  job.level_scale = level;
  if (stroke > 0.0) job.limits.stroke_limit_m = stroke;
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
    if (executed == abort_at) runner.request_abort();
    const rt::CycleReport r = runner.step(*plant, 0, out);
    ++executed;
    if (r.finished) break;
  }
  CALLGRIND_STOP_INSTRUMENTATION;
  if (checksum) {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* p, std::size_t n) {
      for (std::size_t k = 0; k < n; ++k) {
        h = (h ^ static_cast<const unsigned char*>(p)[k]) * 1099511628211ull;
      }
    };
    const rt::Recording& r = job.recording;
    for (const auto* v : {&r.t, &r.aref, &r.a, &r.err, &r.x, &r.dp, &r.ysp, &r.u, &r.a_true}) {
      mix(v->data(), std::min(v->size(), r.samples) * sizeof(double));
    }
    const rt::AbortInfo& ab = job.abort;
    for (double d : {ab.trip.value, ab.trip.limit, ab.t_s, ab.settled_t_s, ab.planned_decel_m_s2,
                     ab.planned_duration_s}) {
      mix(&d, sizeof d);
    }
    std::printf("checksum %016llx samples %zu trip %s at %zu settled %d\n",
                static_cast<unsigned long long>(h), r.samples, rt::to_string(ab.trip.reason),
                ab.at_sample, ab.settled ? 1 : 0);
  }
  std::printf("cycles %ld plant %s noise %d variant %s job %s status %s\n", executed,
              engine ? "engine" : "baseline", noise ? 1 : 0, improved ? "improved" : "paper",
              service ? "service" : "bare", rt::to_string(job.status));
  return job.status == rt::JobStatus::kCompleted || abort_at >= 0 || level != 1.0 || stroke > 0.0
             ? 0
             : 1;
}

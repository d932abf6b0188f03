// Loop figures. Two parts:
//  1. Google Benchmark: the cost of one cycle (JobRunner::step on the SimulatedPlant, fast
//     pacing), i.e. the compute budget used out of the 100 us period.
//  2. Realtime pacing at 10 kHz for --duration_s seconds (default 10; issue 6 asks for 60):
//     the loop thread idle (holding the table), then running an open-loop job on the noisy
//     SimulatedPlant; prints wake-up lateness and compute p50/p99/p99.9/max, overruns and the
//     longest overrun burst, and whether SCHED_FIFO/mlockall were granted.
// Usage: bench_loop [--duration_s=N] [--no_rt] [google-benchmark flags]
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "engine/io/simulated_plant.hpp"
#include "engine/rt/job_runner.hpp"
#include "engine/rt/loop.hpp"

namespace {

using namespace shakelab;

class FeedForward : public control::CycleController {
 public:
  void reset() noexcept override {}
  double update(const io::Measurements&, double, const control::Setpoint& sp) noexcept override {
    return sp.u_ff_v;
  }
};

std::unique_ptr<rt::Job> open_loop_job(std::uint64_t id, double duration_s, double dt_s,
                                       double end_stop_m) {
  auto job = std::make_unique<rt::Job>();
  job->id = id;
  job->controller = std::make_unique<FeedForward>();
  const auto n = static_cast<std::size_t>(duration_s / dt_s);
  job->setpoints.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    job->setpoints[i].u_ff_v = 0.2 * std::cos(2 * 3.14159265358979 * 3.0 * t);
    job->setpoints[i].a_ref_m_s2 = 0.0;
  }
  job->fade_in_s = job->fade_out_s = 0.25;
  job->limits.frozen_cycles = 2000;
  job->prepare(dt_s, end_stop_m);
  return job;
}

void BM_CycleStep(benchmark::State& state) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {true, 7});
  rt::JobRunner runner;
  auto job = open_loop_job(1, 20.0, p.dt_s, p.hydraulic.end_stop_m());
  runner.begin(*job, plant);
  rt::SpscRing<rt::TelemetrySample> ring(16384);
  std::atomic<std::uint64_t> dropped{0};
  const rt::TelemetryOut out{&ring, &dropped};
  rt::TelemetrySample sink[256];
  std::size_t k = 0;
  for (auto _ : state) {
    const rt::CycleReport r = runner.step(plant, 0, out);
    if (++k % 256 == 0) ring.pop_bulk(sink, 256);
    if (r.finished) {
      state.PauseTiming();
      job = open_loop_job(1, 20.0, p.dt_s, p.hydraulic.end_stop_m());
      runner.begin(*job, plant);
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_CycleStep);

void print_summary(const char* what, const rt::LoopStatsSnapshot& s) {
  std::printf("%-8s cycles %llu (paced %llu), overruns %llu, longest burst %llu\n", what,
              static_cast<unsigned long long>(s.cycles),
              static_cast<unsigned long long>(s.paced_cycles),
              static_cast<unsigned long long>(s.overruns),
              static_cast<unsigned long long>(s.longest_overrun_burst));
  std::printf("         lateness us: p50 %7.2f  p99 %7.2f  p99.9 %7.2f  max %8.2f\n",
              s.lateness.p50_s * 1e6, s.lateness.p99_s * 1e6, s.lateness.p999_s * 1e6,
              s.lateness.max_s * 1e6);
  std::printf("         compute  us: p50 %7.2f  p99 %7.2f  p99.9 %7.2f  max %8.2f\n",
              s.compute.p50_s * 1e6, s.compute.p99_s * 1e6, s.compute.p999_s * 1e6,
              s.compute.max_s * 1e6);
}

// Consumes telemetry like the server's hub would, so the loop's ring does not just fill.
void drain_for(rt::Loop& loop, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  rt::TelemetrySample buf[512];
  while (std::chrono::steady_clock::now() < until) {
    while (loop.telemetry().pop_bulk(buf, 512) > 0) {
    }
    rt::LoopEvent e;
    while (loop.events().try_pop(e)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void realtime_figures(double duration_s, bool request_rt) {
  const plant::PlantParams p;
  io::SimulatedPlant plant(p, {true, 11});
  rt::LoopConfig cfg;
  cfg.pacing = rt::Pacing::kRealtime;
  cfg.sched_priority = request_rt ? 80 : 0;
  cfg.lock_memory = request_rt;
  std::printf("\nrealtime pacing, period %.0f us, spin %.0f us, %.0f s idle + %.0f s job\n",
              p.dt_s * 1e6, cfg.spin_s * 1e6, duration_s, duration_s);
  {
    rt::Loop idle(plant, cfg);
    const rt::RtPrivileges priv = idle.start();
    std::printf("SCHED_FIFO %s (errno %d: %s), mlockall %s (errno %d: %s)\n",
                priv.sched_fifo ? "granted" : "refused", priv.sched_errno,
                priv.sched_errno ? std::strerror(priv.sched_errno) : "-",
                priv.memory_locked ? "granted" : "refused", priv.mlock_errno,
                priv.mlock_errno ? std::strerror(priv.mlock_errno) : "-");
    drain_for(idle, duration_s);
    idle.stop();
    print_summary("idle", idle.stats().snapshot());
  }
  {
    plant.reset();
    rt::Loop loop(plant, cfg);
    loop.start();
    auto job = open_loop_job(2, duration_s, p.dt_s, p.hydraulic.end_stop_m());
    loop.submit(job);
    std::unique_ptr<rt::Job> back;
    while (!back) {
      drain_for(loop, 0.1);
      back = loop.take_finished();
    }
    loop.stop();
    print_summary("job", loop.stats().snapshot());
    std::printf("         job %s, %zu samples, telemetry dropped %llu\n",
                rt::to_string(back->status), back->samples_executed,
                static_cast<unsigned long long>(loop.telemetry_dropped()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 10.0;
  bool request_rt = true;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--duration_s=", 13) == 0) {
      duration_s = std::stod(argv[i] + 13);
    } else if (std::strcmp(argv[i], "--no_rt") == 0) {
      request_rt = false;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  realtime_figures(duration_s, request_rt);
  return 0;
}

#pragma once
// Shared by the Google Benchmark programs that compare the engine with a frozen baseline
// (tests/engine/plant/baseline_plant.hpp): repetitions and random interleaving by default, so
// that a change of load on the shared machine hits both variants alike; the load average before
// and after; and a closing table of baseline vs engine from the fastest repetition of each.
//
// A benchmark takes part in the table when its name holds "plant:0" (baseline) or "plant:1"
// (engine) and is otherwise the same. CPU time is used for the ratio: it leaves out the time
// the thread was preempted, which dominates the wall clock when the machine is loaded.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace shakelab::bench {

/// 1-minute load average of the machine, or -1 if /proc/loadavg is not readable.
inline double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = -1.0;
  f >> l;
  return f ? l : -1.0;
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const std::string key = r.run_name.function_name + "/" + r.run_name.args;
      Best& b = best_[key];
      b.cpu = std::min(b.cpu, r.GetAdjustedCPUTime());
      b.real = std::min(b.real, r.GetAdjustedRealTime());
      b.unit = benchmark::GetTimeUnitString(r.time_unit);
      ++b.repetitions;
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    // The plant's baseline by CPU time (one thread); the serial post-processing by wall time
    // (the engine's runs on two threads).
    table("plant:0", "plant:1", "baseline (830f2a4) vs engine, fastest repetition, CPU time [wall]",
          false);
    table("lanes:1", "lanes:2", "serial (lanes:1) vs two lanes, fastest repetition, wall [CPU]",
          true);
  }

 private:
  void table(const std::string& base_tag, const std::string& engine_tag, const char* title,
             bool by_wall) const {
    bool header = false;
    for (const auto& [key, engine] : best_) {
      const auto at = key.find(engine_tag);
      if (at == std::string::npos) continue;
      std::string base_key = key;
      base_key.replace(at, engine_tag.size(), base_tag);
      const auto base = best_.find(base_key);
      if (base == best_.end()) continue;
      if (!header) {
        std::printf("\n%s\n", title);
        std::printf("%-46s %20s %20s %7s\n", "benchmark", "baseline", "engine", "ratio");
        header = true;
      }
      std::string name = key;
      name.erase(at, engine_tag.size() + 1);  // "tag/" or "tag"
      if (!name.empty() && name.back() == '/') name.pop_back();
      const Best& b = base->second;
      const double b1 = by_wall ? b.real : b.cpu, b2 = by_wall ? b.cpu : b.real;
      const double e1 = by_wall ? engine.real : engine.cpu, e2 = by_wall ? engine.cpu : engine.real;
      std::printf("%-46s %8.3f [%7.3f] %-2s %8.3f [%7.3f] %-2s %6.2fx\n", name.c_str(), b1, b2,
                  b.unit, e1, e2, engine.unit, b1 / e1);
    }
  }

  struct Best {
    double cpu = 1e300;
    double real = 1e300;
    const char* unit = "";
    int repetitions = 0;
  };
  std::map<std::string, Best> best_;
};

/// main() of a comparing benchmark: defaults to `repetitions` interleaved repetitions
/// (overridable on the command line) and prints the load average around the run and the ratio
/// tables.
inline int run_main(int argc, char** argv, int repetitions = 5) {
  static std::string reps = "--benchmark_repetitions=" + std::to_string(repetitions);
  static std::string interleave = "--benchmark_enable_random_interleaving=true";
  bool has_reps = false;
  for (int i = 1; i < argc; ++i) {
    has_reps = has_reps || std::string(argv[i]).rfind("--benchmark_repetitions", 0) == 0;
  }
  std::vector<char*> args;
  args.push_back(argv[0]);
  if (!has_reps) {
    args.push_back(reps.data());
    if (repetitions > 1) args.push_back(interleave.data());
  }
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  const double load_before = load_average();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("load average (1 min): %.2f before, %.2f after\n", load_before, load_average());
  benchmark::Shutdown();
  return 0;
}

}  // namespace shakelab::bench

// The archive, both backends: write time and stored size of one 20 s run (seven float64
// channels at 10 kHz from a closed-loop FL + TVC run on the simulated plant with sensor noise,
// as the server archives them), the size of each channel under each codec, and the latency of
// the run listing (first page, last page, count) with 10,000 runs in the archive.
// SQLite is a file in /tmp (synchronous=FULL, as the server runs it); PostgreSQL runs when
// SHAKELAB_TEST_PG_URL names a server (scripts/pg-scratch start build/pg; source build/pg/env)
// and uses a schema of its own, dropped at the end. The scratch server runs with fsync off, so
// its write times leave out the disk flush that the SQLite figures include.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../engine/control/true_fl_params.hpp"
#include "engine/control/complementary_filter.hpp"
#include "engine/control/drive.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/plant/linear_model.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"
#include "storage/archive.hpp"
#include "storage/signal_codec.hpp"

namespace {
using namespace shakelab;

// The seven channels of a 20 s closed-loop run with sensor noise, recorded as the loop does.
std::vector<storage::Signal> run_signals() {
  plant::PlantParams pp;
  signal::RandomReferenceSpec rs;
  const auto a = signal::random_reference(rs);
  const auto mot = signal::integrate_band_limited(a, pp.dt_s, 0.5, 100.0);
  sysid::FrequencyResponse r;
  for (int k = 1; k <= 2000; ++k) r.freq_hz.push_back(0.05 * k);
  r.frf = plant::force_rate_frf(pp, r.freq_hz);
  for (auto h : r.frf) r.inv.push_back(1.0 / h);
  const auto dp = control::fl_drive(a, pp.dt_s, r, control::DriveConvolution::kCircular);
  const auto sp = control::make_fl_setpoints(a, mot.velocity, mot.displacement, dp);
  io::SimulatedPlant plant(pp, {true, 7});
  control::FlTvcController c(control::testing::true_fl(pp), control::FlTvcOptions{});
  control::ComplementaryVelocityFilter velocity(pp.dt_s, 2.0);
  const std::size_t n = sp.size();
  std::vector<double> aref(n), acc(n), err(n), x(n), dpr(n), ysp(n), u(n);
  double last_dpress = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const io::Measurements m = plant.read();
    const double cmd = c.update(m, velocity.update(m.x_m, m.a_m_s2), sp[i]);
    plant.write(cmd);
    plant.advance();
    const double dpress = m.p1_pa - m.p2_pa;
    aref[i] = a[i];
    acc[i] = m.a_m_s2;
    err[i] = a[i] - m.a_m_s2;
    x[i] = m.x_m;
    dpr[i] = i > 0 ? pp.hydraulic.area_m2 * (dpress - last_dpress) / pp.dt_s : 0.0;
    last_dpress = dpress;
    ysp[i] = m.spool_m;
    u[i] = cmd;
  }
  const double dt = pp.dt_s;
  return {{"aref", dt, aref}, {"a", dt, acc},   {"err", dt, err}, {"x", dt, x},
          {"dp", dt, dpr},    {"ysp", dt, ysp}, {"u", dt, u}};
}

const std::vector<storage::Signal>& signals() {
  static const auto s = run_signals();
  return s;
}

struct Backend {
  std::string name;
  std::string url;
};

// Prints, per channel, the bytes under each codec: what shuffling and delta coding buy.
void print_codec_table() {
  std::printf("\nbytes per channel of one 20 s run (200,000 float64 samples, raw 1,600,000 B)\n");
  std::printf("%-6s %10s %10s %13s %19s  chosen\n", "name", "zstd", "shuffle", "delta+shuffle",
              "ratio(chosen/raw)");
  std::size_t raw = 0, chosen = 0, plain = 0;
  for (const auto& s : signals()) {
    const auto z = storage::encode_signal(s.samples, storage::kCodecZstd).bytes.size();
    const auto sh = storage::encode_signal(s.samples, storage::kCodecShuffle).bytes.size();
    const auto ds = storage::encode_signal(s.samples, storage::kCodecDeltaShuffle).bytes.size();
    const auto best = storage::encode_signal(s.samples);
    raw += s.samples.size() * 8;
    chosen += best.bytes.size();
    plain += z;
    std::printf("%-6s %10zu %10zu %13zu %19.3f  %s\n", s.name.c_str(), z, sh, ds,
                static_cast<double>(best.bytes.size()) / (s.samples.size() * 8.0),
                std::string(best.codec).c_str());
  }
  std::printf("run    raw %zu B, plain zstd %zu B, stored %zu B (%.1f %% of raw)\n\n", raw, plain,
              chosen, 100.0 * static_cast<double>(chosen) / static_cast<double>(raw));
}

void BM_ArchiveRun20s(benchmark::State& state, Backend b) {
  storage::Archive archive(b.url, "bench");
  const auto spec = archive.specs().insert({"bench", "t", "bench", "random", "fl_tvc", "{}", "{}"});
  for (auto _ : state) {
    const auto run = archive.runs().insert({spec, std::nullopt, 0.0, "{}", "t", "bench"});
    storage::RunResult r;
    r.finished_at = "t";
    r.metrics = R"({"accel_error_rms_m_s2":0.0075})";
    archive.runs().finish(run, r, signals());
  }
  const auto st = archive.stats();
  state.counters["raw_B_per_run"] = static_cast<double>(st.signal_raw_bytes) / st.runs;
  state.counters["stored_B_per_run"] = static_cast<double>(st.signal_stored_bytes) / st.runs;
  state.counters["db_B_per_run"] = static_cast<double>(st.database_bytes) / st.runs;
}

void BM_ArchiveReadRun(benchmark::State& state, Backend b) {
  storage::Archive archive(b.url, "bench");
  const auto id = archive.runs().list({}, {1, 0}).at(0).id;
  for (auto _ : state) benchmark::DoNotOptimize(archive.runs().get_signals(id));
}

// 10,000 runs of two tables with realistic metrics documents, inserted once.
void fill_10000(storage::Archive& east, storage::Archive& west) {
  const std::string metrics(900, ' ');
  for (auto* a : {&east, &west}) {
    const auto spec = a->specs().insert({"list", "t", "bench", "random", "fl_tvc", "{}", "{}"});
    storage::Transaction t(a->database());
    for (int i = 0; i < 5000; ++i) {
      const auto run = a->runs().insert({spec, std::nullopt, -6.0, R"({"spec_id":1,"level_db":-6})",
                                         "2026-12-14T10:00:00Z", "b"});
      storage::RunResult r;
      r.finished_at = "2026-12-14T10:00:20Z";
      r.metrics = "{" + metrics + "}";
      a->runs().finish(run, r, {});
    }
    t.commit();
  }
}

void BM_ListRuns(benchmark::State& state, Backend b) {
  storage::Archive east(b.url, "east");
  storage::Archive west(b.url, "west");
  if (east.runs().count({std::nullopt, std::nullopt, "*"}) < 10000) fill_10000(east, west);
  const int mode = static_cast<int>(state.range(0));
  for (auto _ : state) {
    if (mode == 0) benchmark::DoNotOptimize(east.runs().list({}, {50, 0}));
    if (mode == 1)
      benchmark::DoNotOptimize(east.runs().list({std::nullopt, std::nullopt, "*"}, {50, 0}));
    if (mode == 2) benchmark::DoNotOptimize(east.runs().list({}, {50, 4950}));
    if (mode == 3) benchmark::DoNotOptimize(east.runs().count({std::nullopt, std::nullopt, "*"}));
  }
  static const char* kLabels[] = {"own table, first 50", "all tables, first 50",
                                  "own table, last 50", "count, all tables"};
  state.SetLabel(kLabels[mode]);
}

}  // namespace

int main(int argc, char** argv) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("shakelab-bench-archive-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::vector<Backend> backends{{"sqlite", "sqlite://" + (dir / "bench.db").string()}};
  std::unique_ptr<storage::Database> admin;
  const std::string schema = "bench_" + std::to_string(getpid());
  if (const char* pg = std::getenv("SHAKELAB_TEST_PG_URL"); pg != nullptr && *pg != '\0') {
    admin = storage::open_database(pg);
    admin->exec("CREATE SCHEMA " + schema);
    const std::string base = pg;
    backends.push_back({"postgresql", base + (base.find('?') == std::string::npos ? "?" : "&") +
                                          "options=-csearch_path%3D" + schema});
  } else {
    std::printf("SHAKELAB_TEST_PG_URL unset: PostgreSQL not measured\n");
  }
  print_codec_table();
  for (const auto& b : backends) {
    benchmark::RegisterBenchmark(("BM_ArchiveRun20s/" + b.name).c_str(), BM_ArchiveRun20s, b)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(10);
    benchmark::RegisterBenchmark(("BM_ArchiveReadRun/" + b.name).c_str(), BM_ArchiveReadRun, b)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_ListRuns/" + b.name).c_str(), BM_ListRuns, b)
        ->DenseRange(0, 3)
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (admin) admin->exec("DROP SCHEMA " + schema + " CASCADE");
  std::filesystem::remove_all(dir);
  return 0;
}

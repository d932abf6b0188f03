// The cost of driving the plant over the I/O link, against the in-process simulator:
//  - BM_InProcessCycle: SimulatedPlant write -> advance -> read (the plant's share of a cycle);
//  - BM_UdpEcho: a bare loopback UDP round trip of a 44-byte datagram to an echo thread, the
//    floor under any protocol;
//  - BM_UdpLockstepCycle: the same cycle through UdpPlant in a lockstep session with the
//    I/O-unit emulator on a thread of this process (one COMMAND, the unit's step, one
//    READING), with the round-trip percentiles the plant itself measured as counters.
// Threads run at normal priority unless --rt is given (SCHED_FIFO when permitted). Timing on a
// shared machine is inflated by others' work: say so when quoting these.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "engine/io/io_unit.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/io/udp_plant.hpp"

namespace {

using namespace shakelab;

bool g_rt = false;

void maybe_fifo(std::thread& t, int prio) {
  if (!g_rt) return;
  sched_param sp{};
  sp.sched_priority = prio;
  (void)pthread_setschedparam(t.native_handle(), SCHED_FIFO, &sp);
}

void BM_InProcessCycle(benchmark::State& state) {
  io::SimulatedPlant plant(plant::PlantParams{}, {true, 7});
  double sink = 0.0, k = 0.0;
  for (auto _ : state) {
    plant.write(0.2 * std::sin(k += 1e-3));
    plant.advance();
    sink += plant.read().a_m_s2;
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_InProcessCycle);

void BM_UdpEcho(benchmark::State& state) {
  io::UdpSocket echo(io::Endpoint::parse("127.0.0.1:0"));
  io::UdpSocket me(io::Endpoint::parse("127.0.0.1:0"));
  me.connect(echo.local());
  std::atomic<bool> stop{false};
  std::thread t([&] {
    std::uint8_t buf[64];
    io::Endpoint from;
    while (!stop) {
      if (!echo.wait_readable(10'000'000)) continue;
      for (long n; (n = echo.receive(buf, &from)) >= 0;) {
        (void)echo.send_to({buf, static_cast<std::size_t>(n)}, from);
      }
    }
  });
  maybe_fifo(t, 81);
  std::uint8_t msg[44] = {}, back[64];
  for (auto _ : state) {
    (void)me.send(msg);
    while (me.receive(back) < 0) (void)me.wait_readable(1'000'000'000);
  }
  stop = true;
  t.join();
}
BENCHMARK(BM_UdpEcho)->UseRealTime();

void BM_UdpLockstepCycle(benchmark::State& state) {
  io::IoUnitConfig uc;
  uc.channels = io::ChannelMap::from_sensors(uc.plant.sensors);
  uc.noise = {true, 7};
  io::IoUnit unit(uc);
  io::UdpSocket sock(io::Endpoint::parse("127.0.0.1:0"));
  std::atomic<bool> stop{false};
  std::thread t([&] { io::serve_io_unit(unit, sock, stop, [](const io::UnitEvent&) {}); });
  maybe_fifo(t, 81);
  io::UdpPlantConfig pc;
  pc.unit = sock.local().to_string();
  pc.local = "127.0.0.1:0";
  pc.channels = uc.channels;
  pc.mode = io::proto::SessionMode::kLockstep;
  io::UdpPlant plant(pc);
  plant.reset();
  double sink = 0.0, k = 0.0;
  for (auto _ : state) {
    plant.write(0.2 * std::sin(k += 1e-3));
    plant.advance();
    sink += plant.read().a_m_s2;
  }
  benchmark::DoNotOptimize(sink);
  const io::LinkFigures l = plant.link_figures();
  state.counters["rtt_p50_us"] = l.rtt.p50_s * 1e6;
  state.counters["rtt_p99_us"] = l.rtt.p99_s * 1e6;
  state.counters["rtt_p999_us"] = l.rtt.p999_s * 1e6;
  state.counters["rtt_max_us"] = l.rtt.max_s * 1e6;
  state.counters["missed"] = static_cast<double>(l.missed);
  stop = true;
  t.join();
}
BENCHMARK(BM_UdpLockstepCycle)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rt") == 0) {
      g_rt = true;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      --i;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}

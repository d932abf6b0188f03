// `shakelab io-unit`: the I/O-unit emulator (engine/io/io_unit) as a process of its own, on
// a UDP port, for tests, demos and commissioning a controller without hardware. Its events go
// to stdout as one JSON object per line; diagnostics go to stderr.
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "engine/io/io_unit.hpp"
#include "server/app/commands.hpp"
#include "server/config/config.hpp"

namespace shakelab::server {
namespace {

struct IoUnitOptions {
  std::string config_file;
  std::string listen = "127.0.0.1:9500";
  bool noise = false;
  std::uint64_t seed = 1;
  // Above the controller loop's default 80: when both share a machine, the loop busy-waits
  // for the unit's answer, so the unit must be able to preempt it.
  int rt_priority = 81;
};

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

const char* mode_name(io::proto::SessionMode m) {
  return m == io::proto::SessionMode::kLockstep ? "lockstep" : "realtime";
}

void print(const nlohmann::json& j) { std::cout << j.dump() << std::endl; }

int run_io_unit(const IoUnitOptions& o) {
  const Config cfg = o.config_file.empty() ? Config{} : load_config(o.config_file);
  io::IoUnit unit(io_unit_config(cfg, {o.noise, o.seed}));
  io::UdpSocket sock(io::Endpoint::parse(o.listen));

  // A unit is a real-time device: ask for what the controller's loop asks for.
  bool fifo = false;
  if (o.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    if (!fifo) std::cerr << "io-unit: SCHED_FIFO refused; running at normal priority\n";
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      std::cerr << "io-unit: mlockall refused: " << std::strerror(errno) << "\n";
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const auto t0 = io::monotonic_ns();
  const auto& uc = unit.config();
  print({{"event", "listening"},
         {"listen", sock.local().to_string()},
         {"unit_id", uc.unit_id},
         {"channels", uc.channels.size()},
         {"cycle_period_ns", static_cast<long>(uc.plant.dt_s * 1e9 + 0.5)},
         {"watchdog_ms", uc.watchdog_s * 1e3},
         {"ramp_ms", uc.ramp_s * 1e3},
         {"noise", o.noise},
         {"seed", o.seed},
         {"sched_fifo", fifo}});
  io::serve_io_unit(unit, sock, g_stop, [&](const io::UnitEvent& e) {
    nlohmann::json j{{"event", io::to_string(e.type)},
                     {"t_s", static_cast<double>(e.wall_ns - t0) * 1e-9},
                     {"monotonic_s", static_cast<double>(e.wall_ns) * 1e-9},
                     {"session", e.session_id},
                     {"mode", mode_name(e.mode)},
                     {"since_last_command_ms", e.since_last_command_s * 1e3},
                     {"plant_t_s", e.plant_t_s},
                     {"x_m", e.x_m},
                     {"v_m_s", e.v_m_s},
                     {"valve_v", e.valve_v},
                     {"max_abs_x_m", e.max_abs_x_m},
                     {"end_stop_contact_m", e.end_stop_contact_m}};
    if (e.type == io::UnitEventType::kSessionRefused) j["reason"] = io::proto::to_string(e.result);
    print(j);
  });
  const io::UnitCounters& c = unit.counters();
  print({{"event", "exit"},
         {"commands", c.commands},
         {"duplicates", c.duplicates},
         {"stale", c.stale},
         {"gap_cycles", c.gap_cycles},
         {"corrupt", c.corrupt},
         {"rejected", c.rejected}});
  return 0;
}

}  // namespace

std::function<int()> add_io_unit_subcommand(CLI::App& app) {
  auto o = std::make_shared<IoUnitOptions>();
  auto* u = app.add_subcommand(
      "io-unit",
      "Emulate a real-time I/O unit: the simulated plant behind the UDP protocol of\n"
      "docs/io-protocol.md, with its own watchdog (no valid command for io_unit.watchdog_ms:\n"
      "the valve output ramps to 0 V and the table is held at rest).");
  u->add_option("--config", o->config_file, "Configuration file (plant, channels, io_unit)")
      ->check(CLI::ExistingFile);
  u->add_option("--listen", o->listen, "HOST:PORT to listen on (port 0 picks a free one)")
      ->capture_default_str();
  u->add_flag("--noise", o->noise, "Electrical noise on the sensors and the valve input");
  u->add_option("--seed", o->seed, "Noise seed (reseeded at every lockstep session)")
      ->capture_default_str();
  u->add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority; 0 = normal scheduling")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  u->footer(
      "Events are printed to stdout as JSON lines (listening, session_opened, session_refused,\n"
      "watchdog_tripped, lockstep_timeout, stop_requested, valve_at_zero, table_at_rest, exit).\n"
      "SIGINT or SIGTERM stops it.\n"
      "Examples:\n"
      "  shakelab io-unit --listen 127.0.0.1:9500\n"
      "  shakelab io-unit --config config/shakelab.jsonc --listen 127.0.0.1:9500 --noise --seed 7");
  return [o] { return run_io_unit(*o); };
}

}  // namespace shakelab::server

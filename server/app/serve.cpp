#include <malloc.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <spdlog/spdlog.h>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>

#include "engine/enum_tables.hpp"
#include "server/app/commands.hpp"
#include "server/app/logging.hpp"
#include "server/app/service.hpp"
#include "server/config/config.hpp"
#include "storage/records.hpp"

namespace shakelab::server {
namespace fs = std::filesystem;

Config resolve_config(const std::string& file, const std::optional<std::string>& data_dir) {
  Config c = file.empty() ? Config{} : load_config(file);
  if (data_dir) c.server.data_dir = *data_dir;
  return c;
}

/// Jobs hand large buffers (recordings, spectra, signals) back when they end. With glibc's
/// default, the first such free raises the mmap threshold to its size, so later buffers come
/// from the heap, fragment it and stay resident: measured with a 400 s run, peak RSS 1.50 GB
/// and 753 MB still held when idle; with a fixed 256 KiB threshold (every large buffer its own
/// mapping, returned when freed), 1.19 GB (the job's stated 0.97 GiB over 118 MB at rest) and
/// 124 MB when idle. Not on the loop: its buffers are allocated before a job starts.
void keep_large_buffers_out_of_the_heap() { (void)mallopt(M_MMAP_THRESHOLD, 256 * 1024); }

int run_serve(const ServeOptions& o) {
  keep_large_buffers_out_of_the_heap();
  Config cfg = resolve_config(o.config_file, o.data_dir);
  if (o.bind) cfg.server.bind = *o.bind;
  if (o.port) cfg.server.port = *o.port;
  if (o.log_level) cfg.server.log_level = *o.log_level;
  if (o.log_format) cfg.server.log_format = *o.log_format;
  if (o.pace) {
    // main() checked the name against rt::Pacing's table; a caller that did not is told.
    const auto pace = enum_from_name<rt::Pacing>(*o.pace);
    if (!pace) throw std::runtime_error("--pace: expected fast or realtime, got " + *o.pace);
    cfg.server.pace = *pace;
  }
  if (o.archive) cfg.server.archive = *o.archive;
  if (o.table_name) {
    storage::validate_table_name(*o.table_name);
    cfg.table.name = *o.table_name;
  }
  if (o.plant) apply_plant_option(cfg, *o.plant);
  validate_config(cfg);

  configure_logging(cfg.server.log_level, cfg.server.log_format);

  boost::system::error_code ec;
  const auto addr = boost::asio::ip::make_address(cfg.server.bind, ec);
  if (ec) throw std::runtime_error("--bind / server.bind: not an IP address: " + cfg.server.bind);
  if (!addr.is_loopback())
    spdlog::warn("binding {} which is reachable from other machines: every client needs a token",
                 cfg.server.bind);

  Service service(cfg);
  service.start();
  const auto port = service.port();
  if (!o.port_file.empty()) {
    std::ofstream(o.port_file) << port << "\n";
  }
  spdlog::info("shakelab {} config={} listening on http://{}:{} database={} plant={} pace={}",
               SHAKELAB_VERSION, cfg.source_file.empty() ? "(defaults)" : cfg.source_file,
               cfg.server.bind, port, service.database_path(), service.plant_kind(),
               rt::to_string(cfg.server.pace));
  // What a new user needs next: where to point a client and the token that lets them in. In
  // JSON log mode stdout carries only JSON lines, so the same goes to the log instead.
  const auto token_file = std::filesystem::absolute(cfg.server.data_dir) / "engineer.token";
  const bool have_token_file = std::filesystem::exists(token_file);
  if (cfg.server.log_format == "json") {
    if (have_token_file) spdlog::info("engineer token file {}", token_file.string());
  } else {
    std::cout << "ShakeLab listening on http://" << cfg.server.bind << ":" << port
              << "  (database: " << service.database_path() << ")" << std::endl;
    if (have_token_file)
      std::cout << "Engineer token: " << token_file.string() << "  (export SHAKELAB_TOKEN=$(cat "
                << token_file.string() << "))" << std::endl;
    else
      std::cout << "Tokens: this archive already has some; make one with `shakelab token "
                   "create --role engineer --name NAME`"
                << std::endl;
  }

  boost::asio::io_context sig_ioc;
  boost::asio::signal_set signals(sig_ioc, SIGINT, SIGTERM);
  signals.async_wait([&](auto, int sig) { spdlog::info("signal {}: shutting down", sig); });
  sig_ioc.run();
  service.stop();
  return 0;
}

}  // namespace shakelab::server

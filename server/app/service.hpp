#pragma once
/// @file The running service: configuration, archive, lab orchestrator, routes, listener,
/// telemetry hub and the I/O threads, wired together.
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "server/config/config.hpp"

namespace shakelab::server {

namespace http {
class Listener;
class Router;
}  // namespace http

/// kServe: the whole service. kInProcess: archive, lab and route table only, with no loop
/// thread, listener or I/O threads: requests go to router().handle() directly and jobs stay
/// queued (the HTTP fuzz target, tests/fuzz/fuzz_http.cpp).
enum class StartMode { kServe, kInProcess };

class Service {
 public:
  explicit Service(Config cfg);
  ~Service();
  /// Opens the archive, starts the lab and listens (kServe). Throws on a bind or database
  /// failure.
  void start(StartMode mode = StartMode::kServe);
  void stop();
  [[nodiscard]] unsigned short port() const;
  [[nodiscard]] std::string database_path() const;
  /// "simulated" | "udp": the kind of the plant the configuration built.
  [[nodiscard]] const char* plant_kind() const;
  /// The route table, for the OpenAPI completeness test.
  [[nodiscard]] const http::Router& router() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shakelab::server

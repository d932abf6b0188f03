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

class Service {
 public:
  explicit Service(Config cfg);
  ~Service();
  /// Opens the archive, starts the lab and listens. Throws on a bind or database failure.
  void start();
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

#pragma once
/// @file The Beast listener and HTTP sessions (after Boost.Beast's advanced server example):
/// one session per connection, a strand each, do_x/on_x pairs kept alive by shared_from_this,
/// a request body limit, a per-request timeout, a cap on concurrent connections and an accept
/// loop that backs off when the process runs out of file descriptors.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>

#include "server/http/router.hpp"

namespace shakelab::server::http {

namespace net = boost::asio;
using tcp = net::ip::tcp;

/// Held by every open connection (HTTP or WebSocket); releasing it frees a connection slot.
using ConnectionTicket = std::shared_ptr<void>;

/// Takes over a connection whose request is a WebSocket upgrade. The ticket must live as
/// long as the connection.
using UpgradeHandler = std::function<void(boost::beast::tcp_stream&& stream, Request&& req,
                                          const std::string& remote, ConnectionTicket ticket)>;

struct ListenerOptions {
  std::size_t body_limit_bytes = 32u << 20;
  double request_timeout_s = 30.0;
  /// Open connections (HTTP and WebSocket) at most; one more is answered 503 and closed.
  std::size_t max_connections = 4096;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Binds and listens; throws std::runtime_error when the address cannot be bound.
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
           std::shared_ptr<const Router> router, UpgradeHandler upgrade, ListenerOptions opts);
  void run();
  void stop();
  [[nodiscard]] unsigned short port() const { return port_; }
  /// Connections open now (HTTP sessions and WebSocket clients).
  [[nodiscard]] std::size_t open_connections() const { return open_->load(); }
  /// Connections refused at the cap, and accept errors, since start.
  [[nodiscard]] std::uint64_t refused_connections() const { return refused_.load(); }
  [[nodiscard]] std::uint64_t accept_errors() const { return accept_errors_.load(); }

 private:
  void do_accept();
  void on_accept(boost::beast::error_code ec, tcp::socket socket);
  void refuse(tcp::socket socket);

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer backoff_timer_;
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point last_error_log_{};
  std::uint64_t errors_since_log_ = 0;
  std::shared_ptr<const Router> router_;
  UpgradeHandler upgrade_;
  ListenerOptions opts_;
  unsigned short port_ = 0;
  std::shared_ptr<std::atomic<std::size_t>> open_ = std::make_shared<std::atomic<std::size_t>>(0);
  std::shared_ptr<std::atomic<std::size_t>> refusing_ =
      std::make_shared<std::atomic<std::size_t>>(0);
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> accept_errors_{0};
};

}  // namespace shakelab::server::http

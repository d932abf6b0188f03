#pragma once
/// @file The Beast listener and HTTP sessions (after Boost.Beast's advanced server example):
/// one session per connection, a strand each, do_x/on_x pairs kept alive by shared_from_this,
/// a request body limit and a per-request timeout.
#include <functional>
#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>

#include "server/http/router.hpp"

namespace shakelab::server::http {

namespace net = boost::asio;
using tcp = net::ip::tcp;

/// Takes over a connection whose request is a WebSocket upgrade.
using UpgradeHandler = std::function<void(boost::beast::tcp_stream&& stream, Request&& req,
                                          const std::string& remote)>;

struct ListenerOptions {
  std::size_t body_limit_bytes = 32u << 20;
  double request_timeout_s = 30.0;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Binds and listens; throws std::runtime_error when the address cannot be bound.
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
           std::shared_ptr<const Router> router, UpgradeHandler upgrade, ListenerOptions opts);
  void run();
  void stop();
  [[nodiscard]] unsigned short port() const { return port_; }

 private:
  void do_accept();
  void on_accept(boost::beast::error_code ec, tcp::socket socket);

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  std::shared_ptr<const Router> router_;
  UpgradeHandler upgrade_;
  ListenerOptions opts_;
  unsigned short port_ = 0;
};

}  // namespace shakelab::server::http

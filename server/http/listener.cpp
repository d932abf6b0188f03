#include "server/http/listener.hpp"

#include <chrono>
#include <optional>

#include <spdlog/spdlog.h>
#include <boost/asio/strand.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "api/problem.hpp"

namespace shakelab::server::http {
namespace beast = boost::beast;

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<const Router> router, UpgradeHandler upgrade,
              ListenerOptions opts)
      : stream_(std::move(socket)),
        router_(std::move(router)),
        upgrade_(std::move(upgrade)),
        opts_(opts) {
    beast::error_code ec;
    auto ep = stream_.socket().remote_endpoint(ec);
    remote_ = ec ? "?" : ep.address().to_string();
  }

  void run() {
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
  }

 private:
  std::chrono::milliseconds timeout() const {
    return std::chrono::milliseconds(static_cast<long long>(opts_.request_timeout_s * 1000));
  }

  void do_read() {
    parser_.emplace();
    parser_->body_limit(opts_.body_limit_bytes);
    parser_->header_limit(64 * 1024);
    stream_.expires_after(timeout());
    bhttp::async_read(stream_, buffer_, *parser_,
                      beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == bhttp::error::end_of_stream || ec == net::error::eof) return do_close();
    if (ec == beast::error::timeout) return;  // idle keep-alive connection: just drop it
    if (ec) {
      // The request could not be read whole: answer with a problem and close.
      Request dummy;
      dummy.version(11);
      dummy.keep_alive(false);
      if (ec == bhttp::error::body_limit) {
        std::ostringstream d;
        d << "the request body exceeds the limit of " << opts_.body_limit_bytes << " bytes";
        return send(
            problem_response(dummy, 413, "payload-too-large", "Payload too large", d.str(), ""),
            true);
      }
      if (ec == net::error::operation_aborted || ec == net::error::connection_reset) return;
      return send(problem_response(dummy, 400, "bad-request", "Bad request",
                                   "malformed HTTP request: " + ec.message(), ""),
                  true);
    }
    Request req = parser_->release();
    if (beast::websocket::is_upgrade(req)) {
      stream_.expires_never();
      if (upgrade_) upgrade_(std::move(stream_), std::move(req), remote_);
      return;
    }
    Response res = router_->handle(req, remote_);
    send(std::move(res), !req.keep_alive());
  }

  void send(Response&& res, bool close) {
    auto sp = std::make_shared<Response>(std::move(res));
    if (close) sp->keep_alive(false);
    res_ = sp;
    stream_.expires_after(timeout());
    bhttp::async_write(
        stream_, *sp,
        beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), sp->need_eof()));
  }

  void on_write(bool close, beast::error_code ec, std::size_t) {
    res_.reset();
    if (ec) return;
    if (close) return do_close();
    do_read();
  }

  void do_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  std::shared_ptr<Response> res_;
  std::shared_ptr<const Router> router_;
  UpgradeHandler upgrade_;
  ListenerOptions opts_;
  std::string remote_;
};

}  // namespace

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<const Router> router, UpgradeHandler upgrade,
                   ListenerOptions opts)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      router_(std::move(router)),
      upgrade_(std::move(upgrade)),
      opts_(opts) {
  beast::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + endpoint.address().to_string() + ":" +
                             std::to_string(endpoint.port()) + ": " + ec.message());
  port_ = acceptor_.local_endpoint().port();
}

void Listener::run() { do_accept(); }

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
  });
}

void Listener::do_accept() {
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted) return;
  if (!ec) {
    std::make_shared<HttpSession>(std::move(socket), router_, upgrade_, opts_)->run();
  } else {
    spdlog::warn("accept failed: {}", ec.message());
  }
  do_accept();
}

}  // namespace shakelab::server::http

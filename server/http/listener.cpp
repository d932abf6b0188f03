#include "server/http/listener.hpp"

#include <optional>
#include <sstream>

#include <spdlog/spdlog.h>
#include <boost/asio/strand.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "api/utf8.hpp"

namespace shakelab::server::http {
namespace beast = boost::beast;

namespace {

/// Frees a connection slot when the last holder of the ticket goes.
struct Slot {
  explicit Slot(std::shared_ptr<std::atomic<std::size_t>> c) : count(std::move(c)) { ++*count; }
  ~Slot() { --*count; }
  Slot(const Slot&) = delete;
  Slot& operator=(const Slot&) = delete;
  std::shared_ptr<std::atomic<std::size_t>> count;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<const Router> router, UpgradeHandler upgrade,
              ListenerOptions opts, ConnectionTicket ticket)
      : stream_(std::move(socket)),
        router_(std::move(router)),
        upgrade_(std::move(upgrade)),
        opts_(opts),
        ticket_(std::move(ticket)) {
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
        d << "the request body exceeds the limit of " << opts_.body_limit_bytes
          << " bytes (server.body_limit_bytes)";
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
      try {
        if (upgrade_) upgrade_(std::move(stream_), std::move(req), remote_, ticket_);
      } catch (const std::exception& e) {
        // The stream went to the handler, which closed it on the way out.
        spdlog::error("telemetry upgrade from {} failed: {}", remote_,
                      api::printable(e.what(), 1024));
      } catch (...) {
        spdlog::error("telemetry upgrade from {} failed with a non-standard exception", remote_);
      }
      return;
    }
    // The last line of defence of the connection: whatever escapes the router (it should not)
    // becomes a fixed 500 and a log line, never a dead process.
    std::optional<Response> res;
    try {
      res.emplace(router_->handle(req, remote_));
    } catch (const std::exception& e) {
      spdlog::error("request from {} failed outside the router: {}", remote_,
                    api::printable(e.what(), 1024));
    } catch (...) {
      spdlog::error("request from {} failed outside the router (non-standard exception)", remote_);
    }
    if (!res) {
      try {
        res.emplace(internal_error_response(req));
      } catch (...) {
        return do_close();
      }
    }
    send(std::move(*res), !req.keep_alive());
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
    if (ec) {
      if (ec == bhttp::error::bad_chunk)
        spdlog::error("a streamed answer to {} failed while it was written; connection closed",
                      remote_);
      return;
    }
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
  ConnectionTicket ticket_;
  std::string remote_;
};

/// A connection over the cap: one 503 problem, then the socket is drained briefly and closed
/// (closing at once, with the request unread, would reset the connection and the client would
/// likely never see the answer).
class Refusal : public std::enable_shared_from_this<Refusal> {
 public:
  Refusal(tcp::socket&& socket, std::shared_ptr<std::atomic<std::size_t>> count,
          std::size_t max_connections)
      : stream_(std::move(socket)), slot_(std::move(count)) {
    const std::string body =
        R"({"type":"https://shakelab.dev/problems/service-unavailable",)"
        R"("title":"Service unavailable","status":503,"detail":"the server has )" +
        std::to_string(max_connections) +
        R"( connections open, its limit (server.max_connections); try again shortly"})";
    text_ =
        "HTTP/1.1 503 Service Unavailable\r\nServer: shakelab\r\n"
        "Content-Type: application/problem+json\r\nRetry-After: 1\r\nConnection: close\r\n"
        "Content-Length: " +
        std::to_string(body.size()) + "\r\n\r\n" + body;
  }
  void run() {
    stream_.expires_after(std::chrono::seconds(2));
    net::async_write(stream_, net::buffer(text_),
                     beast::bind_front_handler(&Refusal::on_write, shared_from_this()));
  }

 private:
  void on_write(beast::error_code ec, std::size_t) {
    if (ec) return;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    drain();
  }
  void drain() {
    stream_.async_read_some(net::buffer(sink_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (!ec) self->drain();
                            });
  }

  beast::tcp_stream stream_;
  Slot slot_;
  std::string text_;
  char sink_[1024];
};

}  // namespace

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<const Router> router, UpgradeHandler upgrade,
                   ListenerOptions opts)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      backoff_timer_(acceptor_.get_executor()),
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
    self->backoff_timer_.cancel();
  });
}

void Listener::do_accept() {
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::refuse(tcp::socket socket) {
  ++refused_;
  // Refusals hold a descriptor for up to 2 s each: past a few, just close.
  if (refusing_->load() >= 64) {
    beast::error_code ec;
    socket.close(ec);
    return;
  }
  std::make_shared<Refusal>(std::move(socket), refusing_, opts_.max_connections)->run();
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    ++accept_errors_;
    ++errors_since_log_;
    // A peer that gave up before accept() is its own problem: accept the next one at once.
    // Anything else (EMFILE, ENFILE, ENOBUFS, ENOMEM) would fail again immediately: without
    // a pause the loop spins at full CPU and floods the log.
    const bool transient =
        ec == net::error::connection_aborted || ec == net::error::connection_reset;
    if (!transient)
      backoff_ =
          std::clamp(backoff_ * 2, std::chrono::milliseconds(10), std::chrono::milliseconds(1000));
    const auto now = std::chrono::steady_clock::now();
    if (now - last_error_log_ >= std::chrono::seconds(1)) {
      spdlog::warn("accept failed: {} ({} failure(s) since the last report); retrying in {} ms",
                   ec.message(), errors_since_log_, transient ? 0 : backoff_.count());
      last_error_log_ = now;
      errors_since_log_ = 0;
    }
    if (transient) return do_accept();
    backoff_timer_.expires_after(backoff_);
    backoff_timer_.async_wait([self = shared_from_this()](beast::error_code e) {
      if (!e) self->do_accept();
    });
    return;
  }
  backoff_ = std::chrono::milliseconds(0);
  if (open_->load() >= opts_.max_connections) {
    refuse(std::move(socket));
  } else {
    auto ticket = std::make_shared<Slot>(open_);
    std::make_shared<HttpSession>(std::move(socket), router_, upgrade_, opts_, std::move(ticket))
        ->run();
  }
  do_accept();
}

}  // namespace shakelab::server::http

#include "server/telemetry/websocket_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

#include "api/mapping.hpp"
#include "api/problem.hpp"

namespace shakelab::server::telemetry {
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

WebSocketSession::WebSocketSession(beast::tcp_stream&& stream, Hub& hub, double rate_hz,
                                   std::size_t queue_frames, std::string hello)
    : ws_(std::move(stream)),
      hub_(hub),
      rate_hz_(rate_hz),
      queue_frames_(queue_frames),
      hello_(std::move(hello)) {}

WebSocketSession::~WebSocketSession() = default;

void WebSocketSession::start(Request req) {
  // A fixed send buffer keeps the bounded queue meaningful: left to autotuning, loopback and
  // LAN sockets grow to 4 MiB (tcp_wmem max), i.e. ~25 s of 1 kHz frames a stalled client would
  // still receive, stale, before the queue filled and drops were counted. 64 KiB (the kernel
  // doubles it) is ~20 such frames and still sustains 1 kHz telemetry at 100 ms of RTT.
  beast::error_code ec;
  ws_.next_layer().socket().set_option(net::socket_base::send_buffer_size(kSendBufferBytes), ec);
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  // The only client message is {"rate_hz": N}: a few bytes, not Beast's 16 MB default.
  ws_.read_message_max(4096);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "shakelab"); }));
  ws_.async_accept(req,
                   beast::bind_front_handler(&WebSocketSession::on_accept, shared_from_this()));
}

void WebSocketSession::on_accept(beast::error_code ec) {
  if (ec) {
    closed_ = true;
    queue_.clear();
    return;
  }
  open_ = true;
  hub_.add(shared_from_this());
  // Messages posted before the handshake completed (the upgrade's initial state message) wait
  // in the queue; hello goes out first.
  queue_.push_front({std::make_shared<const std::string>(hello_), false});
  do_write();
  do_read();
}

void WebSocketSession::do_read() {
  ws_.async_read(read_buf_,
                 beast::bind_front_handler(&WebSocketSession::on_read, shared_from_this()));
}

void WebSocketSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) return close_out();
  // The only client message is {"rate_hz": R}, parsed by the same (fuzzed) api function the
  // contract documents. The answer says what happened: the rate in effect (rounded to a whole
  // decimation of the loop rate), or a problem naming what was wrong; the stream goes on.
  std::string reply;
  try {
    const double r = api::parse_telemetry_client_message(beast::buffers_to_string(read_buf_.data()),
                                                         hub_.max_sample_rate_hz());
    rate_hz_ = hub_.clamp_rate(r);
    reply = api::telemetry_rate(rate_hz_).dump();
  } catch (const api::ApiError& e) {
    reply = api::telemetry_error(e.problem())
                .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  read_buf_.consume(read_buf_.size());
  enqueue(std::make_shared<const std::string>(std::move(reply)), false);
  do_read();
}

void WebSocketSession::offer_frame(std::shared_ptr<const std::string> frame) {
  net::post(ws_.get_executor(), [self = shared_from_this(), f = std::move(frame)]() mutable {
    self->enqueue(std::move(f), true);
  });
}

void WebSocketSession::send_message(std::shared_ptr<const std::string> msg) {
  net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable {
    self->enqueue(std::move(m), false);
  });
}

void WebSocketSession::enqueue(std::shared_ptr<const std::string> msg, bool droppable) {
  if (closed_) return;
  if (droppable) {
    if (frames_queued_ >= queue_frames_) {
      // Drop the oldest queued frame that is not being written.
      for (auto it = queue_.begin() + (writing_.empty() ? 0 : 1); it != queue_.end(); ++it) {
        if (it->droppable) {
          queue_.erase(it);
          --frames_queued_;
          dropped_.fetch_add(1);
          break;
        }
      }
    }
    ++frames_queued_;
  }
  queue_.push_back({std::move(msg), droppable});
  if (open_ && queue_.size() == 1 && writing_.empty()) do_write();
}

void WebSocketSession::do_write() {
  if (queue_.empty()) return;
  const Item& item = queue_.front();
  if (item.droppable) {
    // Frames are shared between clients; this client's drop count goes in front.
    writing_ = "{\"dropped\":" + std::to_string(dropped_.load()) + "," + item.text->substr(1);
  } else {
    writing_ = *item.text;
  }
  ws_.text(true);
  ws_.async_write(net::buffer(writing_),
                  beast::bind_front_handler(&WebSocketSession::on_write, shared_from_this()));
}

void WebSocketSession::on_write(beast::error_code ec, std::size_t) {
  if (!queue_.empty()) {
    if (queue_.front().droppable) --frames_queued_;
    queue_.pop_front();
  }
  writing_.clear();
  if (ec) return close_out();
  do_write();
}

void WebSocketSession::close_out() {
  if (closed_) return;
  closed_ = true;
  open_ = false;
  queue_.clear();
  frames_queued_ = 0;
  hub_.remove(this);
}

}  // namespace shakelab::server::telemetry

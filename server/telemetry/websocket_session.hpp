#pragma once
/// @file One WebSocket telemetry client: a strand, a bounded frame queue that drops the oldest
/// frame when full (counted and reported in the next frame), and an unbounded-in-practice
/// queue for the rare state/event messages.
#include <atomic>
#include <deque>
#include <memory>
#include <string>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "server/telemetry/hub.hpp"

namespace shakelab::server::telemetry {

class WebSocketSession : public Client, public std::enable_shared_from_this<WebSocketSession> {
 public:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;

  WebSocketSession(boost::beast::tcp_stream&& stream, Hub& hub, double rate_hz,
                   std::size_t queue_frames, std::string hello);
  ~WebSocketSession() override;

  /// Completes the handshake, then registers with the hub.
  void start(Request req);

  [[nodiscard]] double rate_hz() const override { return rate_hz_.load(); }
  void offer_frame(std::shared_ptr<const std::string> frame) override;
  void send_message(std::shared_ptr<const std::string> msg) override;

  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(); }
  /// Keeps `ticket` (the listener's connection slot) for as long as the session lives.
  void hold(std::shared_ptr<void> ticket) { ticket_ = std::move(ticket); }

 private:
  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t);
  void enqueue(std::shared_ptr<const std::string> msg, bool droppable);
  void do_write();
  void on_write(boost::beast::error_code ec, std::size_t);
  void close_out();

  static constexpr int kSendBufferBytes = 64 * 1024;  ///< SO_SNDBUF of the client's socket

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer read_buf_;
  Hub& hub_;
  std::atomic<double> rate_hz_;
  std::size_t queue_frames_;
  std::string hello_;
  // Strand-only state.
  struct Item {
    std::shared_ptr<const std::string> text;
    bool droppable;
  };
  std::deque<Item> queue_;
  std::size_t frames_queued_ = 0;
  std::string writing_;
  bool open_ = false;    ///< handshake done: writes may start
  bool closed_ = false;  ///< handshake failed or connection gone: nothing is queued any more
  std::atomic<std::uint64_t> dropped_{0};
  std::shared_ptr<void> ticket_;
};

}  // namespace shakelab::server::telemetry

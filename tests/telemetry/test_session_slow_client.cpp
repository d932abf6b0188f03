// A real WebSocketSession over loopback whose client does not read: push() never blocks, the
// bounded queue drops the oldest frames (counted, and told in each later frame), and broadcast
// messages are all delivered, in order, once the client reads again.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "fake_client.hpp"
#include "server/telemetry/hub.hpp"
#include "server/telemetry/websocket_session.hpp"

namespace shakelab::server::telemetry {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

TEST(WebSocketSession, StalledClientLosesOldestFramesButNoMessage) {
  constexpr std::size_t kQueueFrames = 8;
  constexpr std::size_t kFrames = 200;  // 400 samples x 7 signals: ~55 kB each, 11 MB in all
  constexpr int kMessages = 20;

  HubSettings hs;
  hs.loop_rate_hz = 10000.0;
  hs.frame_rate_hz = 25.0;
  hs.max_sample_rate_hz = 10000.0;
  Hub hub(hs);

  net::io_context ioc;
  tcp::acceptor acceptor(ioc, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  const auto endpoint = acceptor.local_endpoint();

  std::promise<void> handshaken;
  std::promise<void> may_read;
  std::vector<std::string> received;
  std::thread client([&] {
    net::io_context cio;
    websocket::stream<tcp::socket> ws(cio);
    ws.next_layer().open(tcp::v4());
    ws.next_layer().set_option(net::socket_base::receive_buffer_size(4096));
    ws.next_layer().connect(endpoint);
    ws.handshake("127.0.0.1", "/api/v1/telemetry");
    handshaken.set_value();
    may_read.get_future().wait();
    for (;;) {
      beast::flat_buffer b;
      ws.read(b);
      received.push_back(beast::buffers_to_string(b.data()));
      if (received.back().find("\"end\"") != std::string::npos) break;
    }
    beast::error_code ec;
    ws.close(websocket::close_code::normal, ec);
  });

  tcp::socket sock(ioc);
  acceptor.accept(sock);
  beast::flat_buffer buf;
  WebSocketSession::Request req;
  beast::http::read(sock, buf, req);
  auto session = std::make_shared<WebSocketSession>(beast::tcp_stream(std::move(sock)), hub,
                                                    10000.0, kQueueFrames, R"({"type":"hello"})");
  session->start(req);
  std::thread io([&] { ioc.run(); });
  handshaken.get_future().wait();
  while (hub.client_count() == 0) std::this_thread::yield();  // on_accept registered it

  std::vector<Sample> frame_samples(400);
  for (std::size_t f = 0; f < kFrames; ++f) {
    for (std::size_t i = 0; i < frame_samples.size(); ++i)
      frame_samples[i] = testing::indexed_sample(f * 400 + i, 1e-4);
    hub.push(frame_samples.data(), frame_samples.size(), rt::JobKind::kRun,
             1);  // must return: never blocks
    if (f % (kFrames / kMessages) == 0)
      hub.broadcast(R"({"type":"event","n":)" + std::to_string(f / (kFrames / kMessages)) + "}");
  }
  hub.broadcast(R"({"type":"event","event":"end"})");
  EXPECT_EQ(hub.frames_built(), kFrames);

  // Everything posted before this has been handled by the session once it runs.
  std::promise<void> handled;
  net::post(ioc, [&] { handled.set_value(); });
  handled.get_future().wait();
  const std::uint64_t dropped = session->dropped();
  // At most the queue, the one being written and what the kernel buffers hold survive.
  EXPECT_GT(dropped, kFrames / 2);

  may_read.set_value();
  client.join();
  ioc.stop();
  io.join();

  std::vector<int> messages;
  std::vector<nlohmann::json> frames;
  for (const auto& text : received) {
    auto j = nlohmann::json::parse(text);
    if (j["type"] == "frame") frames.push_back(std::move(j));
    if (j["type"] == "event" && j.contains("n")) messages.push_back(j["n"].get<int>());
  }
  ASSERT_EQ(nlohmann::json::parse(received.front())["type"], "hello");
  // No broadcast message was dropped, and they kept their order.
  ASSERT_EQ(messages.size(), static_cast<std::size_t>(kMessages));
  for (int k = 0; k < kMessages; ++k) EXPECT_EQ(messages[k], k);
  // Frames delivered + frames dropped = frames offered; the newest survive.
  EXPECT_EQ(frames.size() + dropped, kFrames);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back()["seq"].get<std::size_t>(), kFrames - 1);
  std::uint64_t last_dropped = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto d = frames[i]["dropped"].get<std::uint64_t>();
    EXPECT_GE(d, last_dropped) << "the drop count is cumulative";
    last_dropped = d;
    if (i > 0)
      EXPECT_GT(frames[i]["seq"].get<std::size_t>(), frames[i - 1]["seq"].get<std::size_t>());
  }
  EXPECT_EQ(last_dropped, dropped);
}

}  // namespace
}  // namespace shakelab::server::telemetry

// A real listener and HTTP session with injected failing handlers: a handler that throws (a
// non-standard exception, an exception while serialising JSON) is answered 500 problem+json
// and the server keeps answering; a streamed body that fails mid-way cuts that connection only.
#include <gtest/gtest.h>

#include <thread>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "server/http/listener.hpp"

namespace shakelab::server::http {
namespace {

class Served {
 public:
  explicit Served(std::shared_ptr<Router> router, ListenerOptions opts = {}) {
    listener_ =
        std::make_shared<Listener>(ioc_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0),
                                   std::move(router), nullptr, opts);
    listener_->run();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~Served() {
    listener_->stop();
    ioc_.stop();
    thread_.join();
  }
  unsigned short port() const { return listener_->port(); }
  Listener& listener() { return *listener_; }

 private:
  net::io_context ioc_;
  std::shared_ptr<Listener> listener_;
  std::thread thread_;
};

/// One request on a fresh connection; the response, or an error code when the connection
/// broke before a whole response came.
struct Reply {
  boost::beast::error_code ec;
  bhttp::response<bhttp::string_body> res;
};
Reply get(unsigned short port, const std::string& target) {
  net::io_context ioc;
  tcp::socket s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  bhttp::request<bhttp::empty_body> req{bhttp::verb::get, target, 11};
  req.set(bhttp::field::host, "127.0.0.1");
  bhttp::write(s, req);
  boost::beast::flat_buffer buf;
  Reply r;
  bhttp::read(s, buf, r.res, r.ec);
  return r;
}

std::shared_ptr<Router> failing_router() {
  auto r = std::make_shared<Router>();
  r->add("GET", "/ok", Role::kNone,
         [](RequestContext& c) { return json_response(c.req, bhttp::status::ok, "{}"); });
  r->add("GET", "/throws-int", Role::kNone, [](RequestContext&) -> Response { throw 7; });
  r->add("GET", "/throws-in-dump", Role::kNone, [](RequestContext& c) {
    return json_response(c.req, bhttp::status::ok, nlohmann::json{{"s", "\xc3\x28"}}.dump());
  });
  r->add("GET", "/stream-fails", Role::kNone, [](RequestContext& c) {
    auto n = std::make_shared<int>(0);
    return streamed_response(c.req, bhttp::status::ok, "text/csv", [n](std::string& out) {
      if (++*n > 3) throw std::runtime_error("archive went away");
      out = "1,2,3\n";
      return true;
    });
  });
  r->add("GET", "/stream", Role::kNone, [](RequestContext& c) {
    auto n = std::make_shared<int>(0);
    return streamed_response(c.req, bhttp::status::ok, "text/csv", [n](std::string& out) {
      out = std::to_string(*n) + "\n";
      return ++*n < 1000;
    });
  });
  return r;
}

TEST(SessionGuard, FailingHandlersAnswer500AndTheServerStaysUp) {
  Served s(failing_router());
  for (const char* t : {"/throws-int", "/throws-in-dump"}) {
    const auto r = get(s.port(), t);
    ASSERT_FALSE(r.ec) << t << ": " << r.ec.message();
    EXPECT_EQ(r.res.result_int(), 500u) << t;
    EXPECT_EQ(r.res[bhttp::field::content_type], "application/problem+json");
    const auto j = nlohmann::json::parse(r.res.body());
    EXPECT_EQ(j["status"], 500);
    EXPECT_EQ(j["type"], "https://shakelab.dev/problems/internal");
  }
  EXPECT_EQ(get(s.port(), "/ok").res.result_int(), 200u);
}

TEST(SessionGuard, StreamedBodies) {
  Served s(failing_router());
  const auto whole = get(s.port(), "/stream");
  ASSERT_FALSE(whole.ec) << whole.ec.message();
  EXPECT_TRUE(whole.res.chunked());
  EXPECT_EQ(whole.res.body().substr(0, 4), "0\n1\n");
  EXPECT_EQ(std::count(whole.res.body().begin(), whole.res.body().end(), '\n'), 1000);
  // A producer that throws mid-way: the client sees a broken body, never a complete one.
  const auto broken = get(s.port(), "/stream-fails");
  EXPECT_TRUE(broken.ec);
  EXPECT_EQ(get(s.port(), "/ok").res.result_int(), 200u);
}

TEST(SessionGuard, ConnectionsOverTheCapGetA503) {
  ListenerOptions o;
  o.max_connections = 2;
  Served s(failing_router(), o);
  net::io_context ioc;
  std::vector<tcp::socket> held;
  for (int i = 0; i < 2; ++i) {
    held.emplace_back(ioc);
    held.back().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), s.port()));
  }
  for (int i = 0; i < 200 && s.listener().open_connections() < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto r = get(s.port(), "/ok");
  ASSERT_FALSE(r.ec) << r.ec.message();
  EXPECT_EQ(r.res.result_int(), 503u);
  EXPECT_EQ(r.res[bhttp::field::content_type], "application/problem+json");
  EXPECT_NE(r.res.body().find("server.max_connections"), std::string::npos);
  EXPECT_EQ(s.listener().refused_connections(), 1u);
  held.clear();  // the slots come back once the sessions see the close
  for (int i = 0; i < 400 && s.listener().open_connections() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(get(s.port(), "/ok").res.result_int(), 200u);
}

}  // namespace
}  // namespace shakelab::server::http

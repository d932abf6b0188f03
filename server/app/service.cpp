#include "server/app/service.hpp"

#include <filesystem>

#include <boost/asio/ip/tcp.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "server/http/listener.hpp"
#include "server/http/router.hpp"

namespace shakelab::server {
namespace fs = std::filesystem;
namespace net = boost::asio;

struct Service::Impl {
  Config cfg;
  net::io_context ioc;
  std::shared_ptr<http::Router> router = std::make_shared<http::Router>();
  std::shared_ptr<http::Listener> listener;
  std::vector<std::thread> threads;
  std::string db_path;
};

Service::Service(Config cfg) : impl_(std::make_unique<Impl>()) { impl_->cfg = std::move(cfg); }

Service::~Service() { stop(); }

void Service::start() {
  auto& m = *impl_;
  fs::create_directories(m.cfg.server.data_dir);
  m.db_path = (fs::path(m.cfg.server.data_dir) / "shakelab.db").string();

  m.router->add("GET", "/api/v1/health", http::Role::kNone, [](http::RequestContext& ctx) {
    nlohmann::json j{{"status", "ok"}, {"version", SHAKELAB_VERSION}, {"plant", "simulated"}};
    return http::json_response(ctx.req, http::bhttp::status::ok, j.dump());
  });

  const auto addr = net::ip::make_address(m.cfg.server.bind);
  m.listener = std::make_shared<http::Listener>(
      m.ioc, net::ip::tcp::endpoint(addr, static_cast<unsigned short>(m.cfg.server.port)),
      m.router, nullptr,
      http::ListenerOptions{m.cfg.server.body_limit_bytes, m.cfg.server.request_timeout_s});
  m.listener->run();
  for (int i = 0; i < 2; ++i) m.threads.emplace_back([&m] { m.ioc.run(); });
}

void Service::stop() {
  if (!impl_) return;
  auto& m = *impl_;
  if (m.listener) m.listener->stop();
  m.ioc.stop();
  for (auto& t : m.threads)
    if (t.joinable()) t.join();
  m.threads.clear();
}

unsigned short Service::port() const { return impl_->listener ? impl_->listener->port() : 0; }
std::string Service::database_path() const { return impl_->db_path; }

}  // namespace shakelab::server

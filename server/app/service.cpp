#include "server/app/service.hpp"
#include "server/app/commands.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include <spdlog/spdlog.h>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "api/mapping.hpp"
#include "server/app/plant_factory.hpp"
#include "server/http/listener.hpp"
#include "server/http/request_metrics.hpp"
#include "server/http/router.hpp"
#include "server/http/routes.hpp"
#include "server/http/static_files.hpp"
#include "server/lab/lab.hpp"
#include "server/lab/tokens.hpp"
#include "server/telemetry/hub.hpp"
#include "server/telemetry/websocket_session.hpp"
#include "storage/archive.hpp"

namespace shakelab::server {
namespace fs = std::filesystem;
namespace net = boost::asio;
namespace bhttp = boost::beast::http;

struct Service::Impl {
  Config cfg;
  net::io_context ioc;
  std::unique_ptr<storage::Archive> archive;
  std::unique_ptr<telemetry::Hub> hub;
  PlantParts plant;
  std::unique_ptr<rt::Loop> loop;
  std::unique_ptr<lab::Lab> lab;
  http::RequestMetrics metrics;
  std::shared_ptr<http::Router> router = std::make_shared<http::Router>();
  std::shared_ptr<http::Listener> listener;
  std::vector<std::thread> threads;
  std::string db_path;
  std::string web_root;

  http::Caller authenticate(const std::string& token) const;
  void audit(const http::RequestContext& c, const http::Response& res);
  void upgrade(boost::beast::tcp_stream&& stream, http::Request&& req, const std::string& remote);
};

http::Caller Service::Impl::authenticate(const std::string& token) const {
  const std::string h = hash_token(token);
  http::Caller who;
  // Every active token is compared in full, in constant time, so the time taken says nothing
  // about how much of a guess was right.
  for (const auto& t : archive->tokens().find_candidates()) {
    if (constant_time_equal(t.hash_hex, h)) {
      who.name = t.name;
      who.token_id = t.id;
      who.role = t.role == storage::Role::kEngineer   ? http::Role::kEngineer
                 : t.role == storage::Role::kOperator ? http::Role::kOperator
                                                      : http::Role::kViewer;
    }
  }
  return who;
}

// Every state-changing request is audited in this one place, refused ones included: who, what,
// on which resource, with which outcome.
void Service::Impl::audit(const http::RequestContext& c, const http::Response& res) {
  storage::AuditEntry e;
  e.at = storage::now_rfc3339();
  e.actor = c.caller.name.empty() ? "anonymous" : c.caller.name;
  e.role = c.caller.role == http::Role::kEngineer   ? "engineer"
           : c.caller.role == http::Role::kOperator ? "operator"
           : c.caller.role == http::Role::kViewer   ? "viewer"
                                                    : "";
  e.action = std::string(c.req.method_string()) + " " + c.route;
  e.target = c.path;
  e.outcome = static_cast<int>(res.result_int());
  try {
    if (e.outcome >= 200 && e.outcome < 300 && !res.body().empty()) {
      const auto j = nlohmann::json::parse(res.body());
      if (j.is_object() && j.contains("id")) e.target += " -> id " + j["id"].dump();
    } else if (e.outcome >= 400) {
      const auto j = nlohmann::json::parse(res.body());
      if (j.is_object() && j.contains("detail")) e.detail = j["detail"].get<std::string>();
    }
  } catch (const std::exception&) {
  }
  try {
    archive->audit().append(e);
  } catch (const std::exception& ex) {
    spdlog::error("audit log write failed: {}", ex.what());
  }
}

void Service::Impl::upgrade(boost::beast::tcp_stream&& stream, http::Request&& req,
                            const std::string& remote) {
  const std::string target(req.target());
  const auto qpos = target.find('?');
  const std::string path = target.substr(0, qpos);
  const auto query = qpos == std::string::npos ? std::map<std::string, std::string>{}
                                               : http::parse_query(target.substr(qpos + 1));
  auto refuse = [&](unsigned status, const char* slug, const char* title,
                    const std::string& detail) {
    auto res = http::problem_response(req, status, slug, title, detail, path);
    res.keep_alive(false);
    boost::beast::error_code ec;
    bhttp::write(stream, res, ec);
    stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
    metrics.count("GET", "/api/v1/telemetry", status);
  };
  if (path != "/api/v1/telemetry")
    return refuse(404, "not-found", "Not found", "no WebSocket endpoint at " + path);
  // Browsers send Origin; it must be allowed, or the page's own origin (same host).
  if (auto o = req.find(bhttp::field::origin); o != req.end()) {
    const std::string origin(o->value());
    bool allowed = false;
    for (const auto& a : cfg.server.allowed_origins) allowed = allowed || a == origin;
    if (auto h = req.find(bhttp::field::host); h != req.end())
      allowed = allowed || origin == "http://" + std::string(h->value());
    if (!allowed)
      return refuse(403, "forbidden", "Forbidden", "origin " + origin + " is not allowed");
  }
  const auto who = router->authenticate(req, query);
  if (who.role == http::Role::kNone)
    return refuse(401, "unauthorized", "Unauthorized",
                  "a valid token is required (Authorization header or ?token=)");
  double rate = cfg.telemetry.max_sample_rate_hz;
  if (auto r = query.find("rate_hz"); r != query.end()) {
    try {
      rate = std::stod(r->second);
    } catch (const std::exception&) {
      return refuse(422, "validation", "Invalid request", "rate_hz must be a number");
    }
    if (!(rate > 0 && rate <= cfg.telemetry.max_sample_rate_hz))
      return refuse(
          422, "validation", "Invalid request",
          "rate_hz must be in (0, " + std::to_string(cfg.telemetry.max_sample_rate_hz) + "]");
  }
  rate = hub->clamp_rate(rate);
  metrics.count("GET", "/api/v1/telemetry", 101);
  spdlog::debug("telemetry client {} ({}) at {} Hz", remote, who.name, rate);
  auto session = std::make_shared<telemetry::WebSocketSession>(
      std::move(stream), *hub, rate, static_cast<std::size_t>(cfg.telemetry.client_queue_frames),
      api::telemetry_hello(rate, cfg.telemetry.frame_rate_hz).dump());
  session->start(std::move(req));
  // The new client learns the table's state at once.
  session->send_message(std::make_shared<const std::string>(
      api::telemetry_state(lab->state_name(), lab->current_job()).dump()));
}

Service::Service(Config cfg) : impl_(std::make_unique<Impl>()) { impl_->cfg = std::move(cfg); }

Service::~Service() { stop(); }

void Service::start() {
  auto& m = *impl_;
  fs::create_directories(m.cfg.server.data_dir);
  m.db_path = archive_url_of(m.cfg, std::nullopt);
  m.archive = std::make_unique<storage::Archive>(m.db_path, m.cfg.table.name);
  // Before recovery: a second server under this table's name would take the first one's
  // running jobs for interrupted.
  m.archive->claim_table();
  spdlog::info("archive {} as table '{}'", m.db_path, m.cfg.table.name);
  const auto recovered = m.archive->mark_interrupted_on_startup(
      "the server stopped while this job was queued or running");
  if (recovered.total() > 0)
    spdlog::warn("marked {} run(s) and {} identification(s) interrupted by the previous shutdown",
                 recovered.runs, recovered.identifications);

  if (m.archive->tokens().count_active() == 0) {
    const std::string token = generate_token();
    m.archive->tokens().insert({"engineer (first start)", storage::Role::kEngineer,
                                hash_token(token), storage::now_rfc3339()});
    const auto path = fs::path(m.cfg.server.data_dir) / "engineer.token";
    {
      std::ofstream out(path, std::ios::trunc);
      out << token << "\n";
    }
    ::chmod(path.c_str(), 0600);
    spdlog::info("first start: an engineer token was written to {}", fs::absolute(path).string());
  }

  telemetry::HubSettings hs;
  hs.loop_rate_hz = 1.0 / m.cfg.plant.dt_s;
  hs.frame_rate_hz = m.cfg.telemetry.frame_rate_hz;
  hs.max_sample_rate_hz = m.cfg.telemetry.max_sample_rate_hz;
  m.hub = std::make_unique<telemetry::Hub>(hs);
  // The composition root: the one place that chooses the plant and builds the loop over it.
  m.plant = make_plant(m.cfg);
  m.loop = std::make_unique<rt::Loop>(*m.plant.plant, loop_config(m.cfg));
  m.lab = std::make_unique<lab::Lab>(m.cfg, *m.archive, *m.hub,
                                     lab::TableParts{*m.loop, *m.plant.plant, m.plant.simulation});

  m.web_root = m.cfg.server.web_root.empty()
                   ? (fs::path(SHAKELAB_SOURCE_DIR) / "clients" / "web").string()
                   : m.cfg.server.web_root;
  m.router->set_authenticator([&m](const std::string& t) { return m.authenticate(t); });
  m.router->set_observer([&m](const http::RequestContext& c, const http::Response& res) {
    const std::string method(c.req.method_string());
    m.metrics.count(method, c.route, res.result_int());
    if (method != "GET" && method != "HEAD") m.audit(c, res);
  });
  m.router->set_fallback([&m](http::RequestContext& c, http::Response& out) {
    return http::serve_static(m.web_root, c, out);
  });
  http::register_routes(*m.router, *m.lab, m.metrics, m.cfg.server.body_limit_bytes);

  const auto priv = m.lab->start();
  if (m.cfg.server.pace == "realtime") {
    if (!priv.sched_fifo)
      spdlog::warn(
          "realtime pacing without SCHED_FIFO (errno {}): expect wake-up jitter; run with "
          "CAP_SYS_NICE on a PREEMPT_RT kernel for a real table",
          priv.sched_errno);
    if (!priv.memory_locked)
      spdlog::warn("realtime pacing without mlockall (errno {}): page faults may delay cycles",
                   priv.mlock_errno);
  }

  const auto addr = net::ip::make_address(m.cfg.server.bind);
  m.listener = std::make_shared<http::Listener>(
      m.ioc, net::ip::tcp::endpoint(addr, static_cast<unsigned short>(m.cfg.server.port)), m.router,
      [&m](boost::beast::tcp_stream&& s, http::Request&& r, const std::string& remote) {
        m.upgrade(std::move(s), std::move(r), remote);
      },
      http::ListenerOptions{m.cfg.server.body_limit_bytes, m.cfg.server.request_timeout_s});
  m.listener->run();
  for (int i = 0; i < 2; ++i) m.threads.emplace_back([&m] { m.ioc.run(); });
}

void Service::stop() {
  if (!impl_) return;
  auto& m = *impl_;
  if (m.listener) m.listener->stop();
  if (m.lab) m.lab->stop();
  m.ioc.stop();
  for (auto& t : m.threads)
    if (t.joinable()) t.join();
  m.threads.clear();
  m.lab.reset();
  m.loop.reset();
  m.plant = {};
  m.hub.reset();
  m.archive.reset();
}

unsigned short Service::port() const { return impl_->listener ? impl_->listener->port() : 0; }
std::string Service::database_path() const { return impl_->db_path; }
const char* Service::plant_kind() const {
  return impl_->plant.plant ? io::to_string(impl_->plant.plant->kind()) : "none";
}
const http::Router& Service::router() const { return *impl_->router; }

}  // namespace shakelab::server

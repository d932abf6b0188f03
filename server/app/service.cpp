#include "server/app/service.hpp"
#include "server/app/commands.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <spdlog/spdlog.h>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "api/mapping.hpp"
#include "api/problem.hpp"
#include "api/query.hpp"
#include "api/utf8.hpp"
#include "server/app/plant_factory.hpp"
#include "server/auth/token_admin.hpp"
#include "server/auth/tokens.hpp"
#include "server/http/listener.hpp"
#include "server/http/request_metrics.hpp"
#include "server/http/router.hpp"
#include "server/http/routes.hpp"
#include "server/http/static_files.hpp"
#include "server/lab/lab.hpp"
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
  std::unique_ptr<TokenAdmin> tokens;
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

  void audit(const http::RequestContext& c, const http::Response& res);
  /// server.allowed_origins with "self" expanded to the server's own origin(s).
  std::vector<std::string> allowed_origins() const;
  void upgrade(boost::beast::tcp_stream&& stream, http::Request&& req, const std::string& remote,
               http::ConnectionTicket ticket);
};

namespace {

/// The top-level "id" of one of our JSON answers, without parsing the rest: a POST /specs
/// answer can hold megabytes of record samples after it.
class TopLevelId : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::optional<std::string> id;
  bool null() override { return leaf(); }
  bool boolean(bool) override { return leaf(); }
  bool number_integer(number_integer_t v) override { return leaf(std::to_string(v)); }
  bool number_unsigned(number_unsigned_t v) override { return leaf(std::to_string(v)); }
  bool number_float(number_float_t, const string_t&) override { return leaf(); }
  bool string(string_t&) override { return leaf(); }
  bool binary(binary_t&) override { return leaf(); }
  bool start_object(std::size_t) override { return open(); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    at_id_ = depth_ == 1 && k == "id";
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  bool leaf(std::optional<std::string> v = std::nullopt) {
    if (at_id_ && depth_ == 1) {
      id = std::move(v);
      return false;  // found: stop reading
    }
    return true;
  }
  bool open() {
    leaf();
    at_id_ = false;
    ++depth_;
    return true;
  }
  bool close() {
    --depth_;
    return true;
  }
  int depth_ = 0;
  bool at_id_ = false;
};

// The audit log's role: the router's name for it, empty for a call without a valid token.
const char* role_text(http::Role r) { return r == http::Role::kNone ? "" : http::role_name(r); }

}  // namespace

// Every state-changing request is audited in this one place, refused ones included: who, what,
// on which resource, with which outcome. Authenticated calls are kept in full; calls without
// a valid token are kept in the bounded form of storage::AuditBounds (cut short, rate-limited),
// because anyone who reaches the port can make them. Every text is made valid UTF-8 first.
void Service::Impl::audit(const http::RequestContext& c, const http::Response& res) {
  storage::AuditEntry e;
  e.at = storage::now_rfc3339();
  e.actor = c.caller.name.empty() ? "anonymous" : api::to_valid_utf8(c.caller.name);
  e.role = role_text(c.caller.role);
  e.action = api::printable(std::string(c.req.method_string()), 32) + " " + c.route;
  e.target = c.path;  // already valid UTF-8
  e.outcome = static_cast<int>(res.result_int());
  const auto& body = res.body();
  if (e.outcome >= 200 && e.outcome < 300 && !body.empty() && !body.producer) {
    TopLevelId sax;
    (void)nlohmann::json::sax_parse(body, &sax);
    if (sax.id) e.target += " -> id " + *sax.id;
  }
  if (e.outcome >= 200 && e.outcome < 300) {
    e.detail = api::to_valid_utf8(c.audit_detail);
  } else if (e.outcome >= 400 && !body.empty()) {
    try {
      const auto j = nlohmann::json::parse(body);
      if (j.is_object() && j.contains("detail") && j["detail"].is_string())
        e.detail = api::to_valid_utf8(j["detail"].get<std::string>());
    } catch (const std::exception&) {
    }
  }
  try {
    if (c.caller.role == http::Role::kNone)
      (void)archive->audit().append_bounded(std::move(e));
    else
      archive->audit().append(e);
  } catch (const std::exception& ex) {
    spdlog::error("audit log write failed: {}", api::printable(ex.what(), 1024));
  }
}

std::vector<std::string> Service::Impl::allowed_origins() const {
  std::vector<std::string> out;
  const std::string port = std::to_string(listener ? listener->port() : cfg.server.port);
  for (const auto& o : cfg.server.allowed_origins) {
    if (o != "self") {
      out.push_back(o);
      continue;
    }
    // The server's own origin, from its configuration (never from the request's Host, which
    // any page can choose: a DNS-rebound page would name itself there).
    const auto addr = net::ip::make_address(cfg.server.bind);
    const std::string host = addr.is_v6() ? "[" + cfg.server.bind + "]" : cfg.server.bind;
    out.push_back("http://" + host + ":" + port);
    if (addr.is_loopback()) out.push_back("http://localhost:" + port);
  }
  return out;
}

namespace {
constexpr std::string_view kBase64 =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}  // namespace

void Service::Impl::upgrade(boost::beast::tcp_stream&& stream, http::Request&& req,
                            const std::string& remote, http::ConnectionTicket ticket) {
  const std::string target(req.target());
  const auto qpos = target.find('?');
  const std::string path = target.substr(0, qpos);
  auto refuse = [&](unsigned status, const std::string& slug, const std::string& title,
                    const std::string& detail) {
    auto res = http::problem_response(req, status, slug, title, detail, api::printable(path));
    res.keep_alive(false);
    boost::beast::error_code ec;
    stream.expires_after(std::chrono::seconds(5));
    bhttp::write(stream.socket(), res, ec);
    stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
    metrics.count("GET", "/api/v1/telemetry", status);
  };
  try {
    if (path != "/api/v1/telemetry")
      return refuse(404, "not-found", "Not found",
                    "no WebSocket endpoint at " + api::printable(path));
    // Beast would refuse a malformed handshake itself, with a plain-text body: check it first.
    const auto version = req[bhttp::field::sec_websocket_version];
    if (req.count(bhttp::field::sec_websocket_version) != 1 || version != "13")
      return refuse(400, "bad-request", "Bad request",
                    "Sec-WebSocket-Version must be given once, as 13 (RFC 6455)");
    const auto k = req[bhttp::field::sec_websocket_key];
    const std::string_view key(k.data(), k.size());
    if (req.count(bhttp::field::sec_websocket_key) != 1 || key.size() != 24 ||
        key.substr(22) != "==" || key.find_first_not_of(kBase64, 0) != 22)
      return refuse(400, "bad-request", "Bad request",
                    "Sec-WebSocket-Key must be given once, 16 bytes in base64 (RFC 6455)");
    // Browsers always send Origin on a WebSocket; it must be one of server.allowed_origins.
    // Clients that are not browsers send none and are judged by their token alone.
    if (req.count(bhttp::field::origin) > 1)
      return refuse(403, "forbidden", "Forbidden", "more than one Origin header");
    if (auto o = req.find(bhttp::field::origin); o != req.end()) {
      const std::string origin(o->value());
      const auto allowed = allowed_origins();
      if (std::find(allowed.begin(), allowed.end(), origin) == allowed.end())
        return refuse(
            403, "forbidden", "Forbidden",
            "origin " + api::printable(origin, 128) + " is not allowed (server.allowed_origins)");
    }
    const auto query = api::Query::parse(qpos == std::string::npos ? "" : target.substr(qpos + 1));
    query.allow_only({"rate_hz", "token"});
    auto who = router->authenticate(req);
    if (who.role == http::Role::kNone && req.count(bhttp::field::authorization) == 0) {
      if (auto t = query.get("token")) who = router->authenticate_token(*t);
    }
    if (who.role == http::Role::kNone)
      return refuse(401, "unauthorized", "Unauthorized",
                    "a valid token is required (Authorization header or ?token=)");
    const double rate =
        hub->clamp_rate(query.number("rate_hz", 0.0, cfg.telemetry.max_sample_rate_hz)
                            .value_or(cfg.telemetry.max_sample_rate_hz));
    metrics.count("GET", "/api/v1/telemetry", 101);
    spdlog::debug("telemetry client {} ({}) at {} Hz", remote, api::printable(who.name), rate);
    auto session = std::make_shared<telemetry::WebSocketSession>(
        std::move(stream), *hub, rate, static_cast<std::size_t>(cfg.telemetry.client_queue_frames),
        api::telemetry_hello(rate, cfg.telemetry.frame_rate_hz).dump());
    session->hold(std::move(ticket));
    session->start(std::move(req));
    // The new client learns the table's state at once.
    session->send_message(std::make_shared<const std::string>(lab->state_message()));
  } catch (const api::ApiError& e) {
    const auto& p = e.problem();
    refuse(static_cast<unsigned>(p.status), p.type.substr(api::kProblemTypeBase.size()), p.title,
           p.detail);
  }
}

Service::Service(Config cfg) : impl_(std::make_unique<Impl>()) { impl_->cfg = std::move(cfg); }

Service::~Service() { stop(); }

void Service::start(StartMode mode) {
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
  } else if (!fs::exists(fs::path(m.cfg.server.data_dir) / "engineer.token")) {
    // Tokens are the archive's, valid on every table: a server joining a shared archive
    // finds them made already and writes none, so it says how to get one.
    spdlog::info(
        "the archive {} already has its tokens (valid on every table of it); use one, or "
        "create one: shakelab token create --role engineer --name NAME --archive {}",
        m.db_path, m.db_path);
  }

  telemetry::HubSettings hs;
  hs.loop_rate_hz = 1.0 / m.cfg.plant.dt_s;
  hs.frame_rate_hz = m.cfg.telemetry.frame_rate_hz;
  hs.max_sample_rate_hz = m.cfg.telemetry.max_sample_rate_hz;
  m.hub = std::make_unique<telemetry::Hub>(hs);
  // The composition root: the one place that chooses the plant and builds the loop over it.
  m.plant = make_plant(m.cfg);
  m.loop = std::make_unique<rt::Loop>(*m.plant.plant, loop_config(m.cfg));
  m.lab = std::make_unique<lab::Lab>(
      m.cfg, *m.archive, *m.hub,
      lab::TableParts{*m.loop, *m.plant.plant, m.plant.simulation, m.plant.link, m.plant.kind});

  m.web_root = m.cfg.server.web_root.empty()
                   ? (fs::path(SHAKELAB_SOURCE_DIR) / "clients" / "web").string()
                   : m.cfg.server.web_root;
  m.tokens = std::make_unique<TokenAdmin>(*m.archive);
  m.router->set_authenticator([&m](const std::string& t) { return m.tokens->authenticate(t); });
  m.router->set_observer([&m](const http::RequestContext& c, const http::Response& res) {
    const std::string method(c.req.method_string());
    m.metrics.count(method, c.route, res.result_int());
    if (method != "GET" && method != "HEAD") m.audit(c, res);
  });
  m.router->set_fallback([&m](http::RequestContext& c, http::Response& out) {
    return http::serve_static(m.web_root, c, out);
  });
  http::register_routes(*m.router, *m.lab, m.metrics, m.cfg.server.body_limit_bytes, *m.archive,
                        *m.tokens);
  if (mode == StartMode::kInProcess) return;

  const auto priv = m.lab->start();
  if (m.cfg.server.pace == rt::Pacing::kRealtime) {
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
      [&m](boost::beast::tcp_stream&& s, http::Request&& r, const std::string& remote,
           http::ConnectionTicket ticket) {
        m.upgrade(std::move(s), std::move(r), remote, std::move(ticket));
      },
      http::ListenerOptions{m.cfg.server.body_limit_bytes, m.cfg.server.request_timeout_s,
                            m.cfg.server.max_connections});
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
const char* Service::plant_kind() const { return impl_->plant.plant ? impl_->plant.kind : "none"; }
const http::Router& Service::router() const { return *impl_->router; }

}  // namespace shakelab::server

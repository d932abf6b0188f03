// libFuzzer target: raw bytes parsed as an HTTP request (Beast's parser, as the session does)
// and answered by the service's own route table in-process: the router, authentication, the
// strict query parser, every handler and the lab behind them, the audit observer and the
// static files, over a temporary archive and the simulated plant (Service StartMode
// kInProcess: no sockets, no loop thread; jobs stay queued). Every answer must be a status in
// 100..599; a 4xx/5xx is problem+json; JSON bodies (streamed ones drained) are valid UTF-8
// JSON; and no answer carries a byte of a file outside the web root.
#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "api/utf8.hpp"
#include "fuzz_support.hpp"
#include "server/app/service.hpp"
#include "server/auth/tokens.hpp"
#include "server/http/router.hpp"
#include "storage/archive.hpp"
#include "storage/time.hpp"

namespace fs = std::filesystem;
namespace bhttp = boost::beast::http;
using namespace shakelab;

namespace {

constexpr const char* kToken = "fuzz-engineer";  // the seeds' bearer token
constexpr int kInputsPerService = 2000;  // a fresh archive and lab now and then: jobs queued
                                         // by earlier inputs would keep the table busy

struct Harness {
  fs::path dir;
  std::unique_ptr<server::Service> service;
  int inputs = 0;
  // Everything the requests to this service have said (apart from their own token): the
  // archive keeps it (a spec's name), so a later answer may repeat it without leaking.
  std::string asked;

  void restart() {
    service.reset();
    if (!dir.empty()) fs::remove_all(dir);
    const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    std::string tmpl = (base / "shakelab-fuzz-XXXXXX").string();
    FUZZ_CHECK(::mkdtemp(tmpl.data()) != nullptr);
    dir = tmpl;
    server::Config cfg;
    cfg.server.data_dir = dir.string();
    cfg.server.archive = "sqlite://" + (dir / "shakelab.db").string();
    cfg.server.log_level = "off";
    // Small budget: references that would take seconds to build are refused before they are.
    cfg.server.job_memory_budget_bytes = std::size_t{64} << 20;
    {
      storage::Archive a(cfg.server.archive, cfg.table.name);
      a.tokens().insert(
          {"fuzz", storage::Role::kEngineer, server::hash_token(kToken), storage::now_rfc3339()});
    }
    service = std::make_unique<server::Service>(cfg);
    service->start(server::StartMode::kInProcess);
    inputs = 0;
    asked.clear();
  }
  ~Harness() {
    service.reset();
    if (!dir.empty()) fs::remove_all(dir);
  }
};

Harness* harness = nullptr;

bool is_json(std::string_view ct) {
  return ct.rfind("application/json", 0) == 0 || ct.rfind("application/problem+json", 0) == 0;
}

// The input with every `%XX` decoded, so that a secret the request itself spells (and the
// answer may echo, e.g. in a 404's path) is not taken for a leak.
std::string percent_decoded(std::string_view in) {
  std::string out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '%' && i + 2 < in.size() && std::isxdigit(static_cast<unsigned char>(in[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(in[i + 2]))) {
      out += static_cast<char>(std::stoi(std::string(in.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      out += in[i];
    }
  }
  return out;
}

// What the request itself says, apart from its own Authorization header (a body or a path
// may spell the token too, and an answer may echo them).
std::string request_text(std::string_view in) {
  std::string text(in);
  const std::string bearer = std::string("Authorization: Bearer ") + kToken;
  for (auto p = text.find(bearer); p != std::string::npos; p = text.find(bearer))
    text.erase(p, bearer.size());
  return text + "\n" + percent_decoded(text);
}

void check_answer(const server::http::Response& res, const std::string& asked) {
  const unsigned status = res.result_int();
  FUZZ_CHECK(status >= 100 && status <= 599);
  std::string body = res.body();
  if (res.body().producer) {
    body.clear();
    std::string piece;
    for (int i = 0; i < 100000; ++i) {
      piece.clear();
      const bool more = res.body().producer(piece);
      body += piece;
      if (!more) break;
    }
  }
  const std::string ct(res[bhttp::field::content_type]);
  if (status >= 400) FUZZ_CHECK(ct == "application/problem+json");
  if (is_json(ct) && !body.empty()) {
    FUZZ_CHECK(shakelab::api::is_valid_utf8(body));
    const auto j = nlohmann::json::parse(body);  // throws (a finding) on anything but JSON
    if (status >= 400) FUZZ_CHECK(j.at("status") == status);
  }
  // No file from outside the web root (passwd, the archive) and never the token.
  for (const char* secret : {"root:x:0:0", "SQLite format 3", kToken})
    if (asked.find(secret) == std::string::npos) FUZZ_CHECK(body.find(secret) == std::string::npos);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  harness = new Harness;
  harness->restart();
  std::atexit([] { delete harness; });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (++harness->inputs > kInputsPerService) harness->restart();
  bhttp::request_parser<bhttp::string_body> parser;
  parser.eager(true);
  parser.body_limit(1u << 20);
  parser.header_limit(64 * 1024);
  boost::beast::error_code ec;
  std::size_t used = 0;
  while (used < size && !parser.is_done()) {
    const std::size_t n = parser.put(boost::asio::buffer(data + used, size - used), ec);
    if (ec) return 0;  // the session answers 400 itself; nothing reaches the router
    if (n == 0) break;
    used += n;
  }
  if (!parser.is_done()) {
    parser.put_eof(ec);
    if (ec || !parser.is_done()) return 0;
  }
  auto req = parser.release();
  if (boost::beast::websocket::is_upgrade(req)) return 0;  // needs a socket
  harness->asked += request_text({reinterpret_cast<const char*>(data), size});
  check_answer(harness->service->router().handle(req, "fuzz"), harness->asked);
  return 0;
}

#include "server/http/static_files.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace shakelab::server::http {
namespace fs = std::filesystem;

namespace {
std::string mime_of(const fs::path& p) {
  const auto e = p.extension().string();
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".js" || e == ".mjs") return "text/javascript; charset=utf-8";
  if (e == ".css") return "text/css; charset=utf-8";
  if (e == ".json") return "application/json";
  if (e == ".svg") return "image/svg+xml";
  if (e == ".png") return "image/png";
  if (e == ".ico") return "image/x-icon";
  return "application/octet-stream";
}
}  // namespace

bool serve_static(const std::string& root, const RequestContext& ctx, Response& out) {
  if (root.empty()) return false;
  std::string rel = ctx.path == "/" ? "index.html" : ctx.path.substr(1);
  if (rel.find("..") != std::string::npos || rel.find('\0') != std::string::npos) return false;
  if (rel.rfind("node_modules/", 0) == 0 && rel.rfind("node_modules/uplot/dist/", 0) != 0)
    return false;
  const fs::path p = fs::path(root) / rel;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = text_response(ctx.req, bhttp::status::ok, ss.str(), mime_of(p));
  out.set(bhttp::field::cache_control, "no-cache");
  return true;
}

}  // namespace shakelab::server::http

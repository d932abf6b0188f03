#include "server/http/static_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <vector>

#include "api/utf8.hpp"

namespace shakelab::server::http {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxStaticBytes = 16u << 20;  // the largest monitor file is ~100 KB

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

bool acceptable_segment(const std::string& s) {
  if (s.empty() || s.front() == '.') return false;  // "", ".", "..", hidden files
  for (unsigned char c : s)
    if (c == '/' || c == '\\' || c < 0x20 || c == 0x7F) return false;
  return api::is_valid_utf8(s);
}

/// True when `p` is `root` or below it, component by component (so /srv/web2 is not inside
/// /srv/web).
bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (q == p.end() || *r != *q) return false;
  }
  return true;
}

/// Reads a regular file opened without following a final symbolic link; nullopt otherwise.
std::optional<std::string> read_regular(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return std::nullopt;
  std::optional<std::string> out;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
      static_cast<std::size_t>(st.st_size) <= kMaxStaticBytes) {
    std::string data(static_cast<std::size_t>(st.st_size), '\0');
    std::size_t got = 0;
    while (got < data.size()) {
      const ssize_t n = ::read(fd, data.data() + got, data.size() - got);
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    if (got == data.size()) out = std::move(data);
  }
  ::close(fd);
  return out;
}

}  // namespace

std::optional<fs::path> resolve_static(const std::string& root, std::string_view raw) {
  if (root.empty() || raw.empty() || raw.front() != '/') return std::nullopt;
  std::vector<std::string> segs;
  if (raw == "/") {
    segs.emplace_back("index.html");
  } else {
    std::size_t start = 1;
    while (start <= raw.size()) {
      std::size_t end = raw.find('/', start);
      if (end == std::string_view::npos) end = raw.size();
      auto seg = decode_segment(raw.substr(start, end - start));
      if (!seg || !acceptable_segment(*seg)) return std::nullopt;
      segs.push_back(std::move(*seg));
      start = end + 1;
    }
  }
  if (segs.front() == "node_modules" &&
      (segs.size() < 4 || segs[1] != "uplot" || segs[2] != "dist"))
    return std::nullopt;
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  fs::path p = base;
  for (const auto& s : segs) p /= s;
  const fs::path real = fs::canonical(p, ec);
  if (ec || !inside(base, real) || !fs::is_regular_file(real, ec)) return std::nullopt;
  return real;
}

bool serve_static(const std::string& root, const RequestContext& ctx, Response& out) {
  const auto file = resolve_static(root, ctx.raw_path);
  if (!file) return false;
  auto data = read_regular(*file);
  if (!data) return false;
  out = text_response(ctx.req, bhttp::status::ok, std::move(*data), mime_of(*file));
  out.set(bhttp::field::cache_control, "no-cache");
  return true;
}

}  // namespace shakelab::server::http

// libFuzzer target: the static-file fallback's path resolution (server/http/static_files,
// resolve_static) and the strict percent-decoding of a path segment (http_types,
// decode_segment) that the router and it share. The input is a request target's raw path.
// A temporary web root holds a few servable files, a hidden file, a symbolic link inside it,
// links that lead out of it, a node_modules folder and, next to the root, a secret file and a
// sibling folder whose name extends the root's ("web2"). Invariants: a resolved path is one of
// the servable files (checked against that fixed list, not against the resolver's own rules);
// nothing outside the root, no hidden file, no link out of the root, no folder is ever
// resolved; decode_segment never grows a segment and inverts full percent-encoding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "server/http/http_types.hpp"
#include "server/http/static_files.hpp"

namespace fs = std::filesystem;
using shakelab::server::http::decode_segment;
using shakelab::server::http::resolve_static;

namespace {

struct WebRoot {
  fs::path dir;      // the temporary folder: web/, web2/, secret
  std::string root;  // dir/web
  std::set<fs::path> servable;

  WebRoot() {
    std::string tmpl = (fs::temp_directory_path() / "shakelab-fuzz-web-XXXXXX").string();
    FUZZ_CHECK(::mkdtemp(tmpl.data()) != nullptr);
    dir = fs::canonical(tmpl);
    const fs::path web = dir / "web";
    root = web.string();
    auto file = [](const fs::path& p) {
      fs::create_directories(p.parent_path());
      std::ofstream(p) << "x";
    };
    for (const char* f : {"index.html", "js/app.js", "css/app.css", "a b.html", "%41.html",
                          "node_modules/uplot/dist/uPlot.iife.min.js"}) {
      file(web / f);
      servable.insert(web / f);
    }
    file(web / ".secret");
    file(web / "node_modules/other/index.js");
    file(web / "node_modules/uplot/package.json");
    file(dir / "secret");
    file(dir / "web2/index.html");
    fs::create_symlink(web / "js/app.js", web / "inside-link.js");  // resolves to js/app.js
    fs::create_symlink(dir / "secret", web / "outside-link");
    fs::create_symlink(dir, web / "up");
    fs::create_directory_symlink("/etc", web / "etc");
  }
  ~WebRoot() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

WebRoot* web = nullptr;

std::string percent_encode_all(std::string_view s) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    out += '%';
    out += kHex[c >> 4];
    out += kHex[c & 15];
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  web = new WebRoot;
  std::atexit([] { delete web; });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view raw(reinterpret_cast<const char*>(data), size);
  if (const auto seg = decode_segment(raw)) {
    FUZZ_CHECK(seg->size() <= raw.size());
    if (raw.find('%') == std::string_view::npos) FUZZ_CHECK(*seg == raw);
    FUZZ_CHECK(decode_segment(percent_encode_all(*seg)) == *seg);
  }
  if (const auto file = resolve_static(web->root, raw)) {
    if (web->servable.count(*file) == 0) {
      std::fprintf(stderr, "fuzz_static_files: resolved %s\n", file->c_str());
      FUZZ_CHECK(!"resolved a path that is not a servable file of the web root");
    }
  }
  return 0;
}

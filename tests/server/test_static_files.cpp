// The static-file fallback serves regular files inside the web root only, whatever the bytes
// of the target: absolute paths, every kind of slash, percent-encoding, dot segments, NUL,
// symbolic links out of the root, special files.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "server/http/static_files.hpp"

namespace shakelab::server::http {
namespace {
namespace fs = std::filesystem;

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() /
            ("shakelab-static-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(base_);
    root_ = base_ / "web";
    fs::create_directories(root_ / "js");
    fs::create_directories(root_ / "node_modules/uplot/dist");
    fs::create_directories(base_ / "web2");
    write(root_ / "index.html", "<html>index</html>");
    write(root_ / "js/app.js", "app");
    write(root_ / ".env", "SECRET");
    write(root_ / "node_modules/uplot/dist/uPlot.js", "uplot");
    write(root_ / "node_modules/uplot/package.json", "{}");
    write(base_ / "secret.token", "TOKEN");
    write(base_ / "web2/x.js", "sibling");
    fs::create_symlink(base_ / "secret.token", root_ / "link-out");
    fs::create_symlink(base_, root_ / "dir-out");
    fs::create_symlink(root_ / "js/app.js", root_ / "link-in.js");
    ::mkfifo((root_ / "fifo").c_str(), 0600);
  }
  void TearDown() override { fs::remove_all(base_); }
  static void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }
  std::optional<fs::path> at(std::string_view target) const {
    return resolve_static(root_.string(), target);
  }

  fs::path base_, root_;
};

TEST_F(StaticFiles, ServesRegularFilesInsideTheRoot) {
  EXPECT_EQ(at("/"), fs::canonical(root_ / "index.html"));
  EXPECT_EQ(at("/index.html"), fs::canonical(root_ / "index.html"));
  EXPECT_EQ(at("/js/app.js"), fs::canonical(root_ / "js/app.js"));
  EXPECT_EQ(at("/js/%61pp.js"), fs::canonical(root_ / "js/app.js"));
  EXPECT_EQ(at("/link-in.js"), fs::canonical(root_ / "js/app.js"));  // a link inside is fine
  EXPECT_EQ(at("/node_modules/uplot/dist/uPlot.js"),
            fs::canonical(root_ / "node_modules/uplot/dist/uPlot.js"));
}

TEST_F(StaticFiles, NothingOutsideTheRootWhateverTheBytes) {
  const std::string secret = (base_ / "secret.token").string();
  const std::string absolute = "/" + secret;  // "//tmp/.../secret.token"
  for (const std::string& t : std::vector<std::string>{absolute,
                                                       "//etc/passwd",
                                                       "///etc/shadow",
                                                       "/%2fetc%2fpasswd",
                                                       "/%2Fetc/passwd",
                                                       "//proc/self/environ",
                                                       "/../secret.token",
                                                       "/js/../../secret.token",
                                                       "/..%2fsecret.token",
                                                       "/%2e%2e/secret.token",
                                                       "/%2e%2e%2fsecret.token",
                                                       "/js/..%5c..%5csecret.token",
                                                       "/..\\secret.token",
                                                       "/js\\..\\..\\secret.token",
                                                       "/%5c%5cetc%5cpasswd",
                                                       "/link-out",
                                                       "/dir-out/secret.token",
                                                       "/../web2/x.js",
                                                       "/index.html%00.js",
                                                       std::string("/index.html\0.js", 16),
                                                       "/./index.html",
                                                       "/js//app.js",
                                                       "/js/app.js/",
                                                       "/.env",
                                                       "/%2eenv",
                                                       "/fifo",
                                                       "/js",
                                                       "/js/",
                                                       "/node_modules/uplot/package.json",
                                                       "/node_modules/../index.html",
                                                       "/%ff",
                                                       "/%c0%ae%c0%ae/secret.token",
                                                       "/%",
                                                       "/%zz",
                                                       "",
                                                       "index.html",
                                                       "/\x01",
                                                       "/js/app.js%0a"}) {
    EXPECT_FALSE(at(t).has_value()) << t;
  }
}

TEST_F(StaticFiles, AnswersOnlyWithTheFile) {
  Request req{bhttp::verb::get, "/js/app.js", 11};
  RequestContext ctx{req};
  ctx.raw_path = "/js/app.js";
  Response out;
  ASSERT_TRUE(serve_static(root_.string(), ctx, out));
  EXPECT_EQ(out.body(), "app");
  EXPECT_EQ(out[bhttp::field::content_type], "text/javascript; charset=utf-8");
  ctx.raw_path = "/fifo";  // would block a plain open(): refused without opening
  EXPECT_FALSE(serve_static(root_.string(), ctx, out));
  EXPECT_FALSE(serve_static("", ctx, out));
}

}  // namespace
}  // namespace shakelab::server::http

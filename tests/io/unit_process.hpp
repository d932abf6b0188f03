#pragma once
// `shakelab io-unit` as a child process of a test: started on a free loopback port, its JSON
// event lines read from its stdout, killed at will.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace shakelab::io::testing {

class UnitProcess {
 public:
  /// Starts `shakelab io-unit --listen 127.0.0.1:0 <args...>` and waits for its "listening".
  explicit UnitProcess(std::vector<std::string> args) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    std::vector<std::string> argv{SHAKELAB_BIN, "io-unit", "--listen", "127.0.0.1:0"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    if (posix_spawn(&pid_, SHAKELAB_BIN, &fa, nullptr, cargv.data(), environ) != 0) {
      throw std::runtime_error("cannot start " + std::string(SHAKELAB_BIN));
    }
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    out_ = fds[0];
    const nlohmann::json hello = next_event(10.0);
    if (hello.value("event", "") != "listening") throw std::runtime_error("io-unit did not start");
    const std::string addr = hello["listen"];
    port_ = static_cast<std::uint16_t>(std::stoi(addr.substr(addr.rfind(':') + 1)));
  }
  ~UnitProcess() {
    kill(SIGKILL);
    if (out_ >= 0) ::close(out_);
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }

  void kill(int sig) {
    if (pid_ > 0) {
      ::kill(pid_, sig);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }

  /// The next JSON line within `timeout_s` (null when none came).
  nlohmann::json next_event(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const auto nl = buf_.find('\n');
      if (nl != std::string::npos) {
        const std::string line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return nlohmann::json::parse(line);
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            end - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) return nullptr;
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) return nullptr;
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// Waits for an event of `type`, keeping the others seen on the way in `seen`.
  nlohmann::json wait_for(const std::string& type, double timeout_s,
                          std::vector<nlohmann::json>* seen = nullptr) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      const double left =
          std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      nlohmann::json e = next_event(left);
      if (e.is_null()) break;
      if (seen) seen->push_back(e);
      if (e.value("event", "") == type) return e;
    }
    return nullptr;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::uint16_t port_ = 0;
  std::string buf_;
};

}  // namespace shakelab::io::testing

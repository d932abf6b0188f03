#pragma once
/// @file The subcommands of the `shakelab` binary.
#include <functional>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace shakelab::server {

struct ServeOptions {
  std::string config_file;
  std::optional<std::string> bind;
  std::optional<int> port;
  std::optional<std::string> data_dir;
  std::optional<std::string> log_level;
  std::optional<std::string> pace;
  std::string port_file;
};

struct TokenOptions {
  std::string role;
  std::string name = "cli";
  std::optional<std::string> data_dir;
  std::string config_file;
};

/// Adds `reproduce` with its options; the returned callable runs it after parsing.
std::function<int()> add_reproduce_subcommand(CLI::App& app);

int run_serve(const ServeOptions& opts);
int run_token_create(const TokenOptions& opts);

}  // namespace shakelab::server

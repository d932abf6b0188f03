#pragma once
/// @file The subcommands of the `shakelab` binary.
#include <cstdint>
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
  std::optional<std::string> log_format;
  std::optional<std::string> pace;
  std::optional<std::string> archive;     ///< overrides server.archive
  std::optional<std::string> table_name;  ///< overrides table.name
  std::optional<std::string> plant;  ///< "simulated" | "udp://HOST:PORT"
  std::string port_file;
};

struct TokenOptions {
  std::string role;
  std::string name = "cli";
  std::optional<std::string> data_dir;
  std::string config_file;
  std::optional<std::string> archive;     ///< overrides server.archive
  std::optional<std::string> table_name;  ///< overrides table.name (the audit entry's table)
  std::int64_t id = 0;  ///< revoke
};

struct ArchiveOptions {
  std::string config_file;
  std::optional<std::string> data_dir;
  std::optional<std::string> archive;     ///< URL, overrides server.archive
  std::optional<std::string> table_name;  ///< overrides table.name
  int older_than_days = 0;
  bool keep_approved = false;
  bool full = false;     ///< check: decode every signal too
  std::string from, to;  ///< copy
};

struct Config;
/// The archive URL a command uses: the flag, else server.archive, else sqlite DATA_DIR/shakelab.db.
std::string archive_url_of(const Config& cfg, const std::optional<std::string>& flag);
/// Who runs a CLI command, for the audit log: "cli:USER@HOST".
std::string cli_actor();

/// Adds `reproduce` with its options; the returned callable runs it after parsing.
std::function<int()> add_reproduce_subcommand(CLI::App& app);
/// Adds `io-unit` (the I/O-unit emulator) with its options; the callable runs it.
std::function<int()> add_io_unit_subcommand(CLI::App& app);

int run_serve(const ServeOptions& opts);
int run_token_create(const TokenOptions& opts);
int run_token_list(const TokenOptions& opts);
/// Exit 3: no such token; 4: already revoked, or the last active engineer token.
int run_token_revoke(const TokenOptions& opts);
int run_archive_prune(const ArchiveOptions& opts);
int run_archive_copy(const ArchiveOptions& opts);
int run_archive_check(const ArchiveOptions& opts);

}  // namespace shakelab::server

#include <filesystem>
#include <iostream>

#include "server/app/commands.hpp"
#include "server/config/config.hpp"
#include "server/auth/tokens.hpp"
#include "storage/archive.hpp"

namespace shakelab::server {
namespace fs = std::filesystem;

int run_token_create(const TokenOptions& o) {
  Config cfg = o.config_file.empty() ? Config{} : load_config(o.config_file);
  if (o.data_dir) cfg.server.data_dir = *o.data_dir;
  if (o.table_name) cfg.table.name = *o.table_name;
  const auto db = archive_url_of(cfg, o.archive);
  if (db.rfind("postgresql:", 0) != 0) fs::create_directories(cfg.server.data_dir);
  storage::Archive archive(db, cfg.table.name);
  const std::string token = generate_token();
  const auto id = archive.tokens().insert(
      {o.name, storage::parse_role(o.role), hash_token(token), storage::now_rfc3339()});
  archive.audit().append({0, storage::now_rfc3339(), cli_actor(), "", "token create",
                          "tokens/" + std::to_string(id), 201, o.role + " " + o.name});
  // The token itself is shown once and never stored.
  std::cout << token << std::endl;
  std::cerr << "created " << o.role << " token '" << o.name << "' (id " << id << ") in "
            << archive.database().location()
            << "; it is not shown again. It is valid on every table of this archive.\n";
  return 0;
}

}  // namespace shakelab::server

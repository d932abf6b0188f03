#include <cstdio>
#include <filesystem>
#include <iostream>

#include "api/problem.hpp"
#include "server/app/commands.hpp"
#include "server/auth/token_admin.hpp"
#include "server/auth/tokens.hpp"
#include "server/config/config.hpp"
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

namespace {

std::unique_ptr<storage::Archive> open_archive(const TokenOptions& o) {
  Config cfg = o.config_file.empty() ? Config{} : load_config(o.config_file);
  if (o.data_dir) cfg.server.data_dir = *o.data_dir;
  if (o.table_name) cfg.table.name = *o.table_name;
  return std::make_unique<storage::Archive>(archive_url_of(cfg, o.archive), cfg.table.name);
}

}  // namespace

int run_token_list(const TokenOptions& o) {
  auto archive = open_archive(o);
  TokenAdmin admin(*archive);
  std::printf("%6s  %-8s  %-24s  %-24s  %-24s  %s\n", "ID", "ROLE", "CREATED", "LAST USED",
              "REVOKED", "NAME");
  for (const auto& t : admin.list()) {
    std::printf("%6lld  %-8s  %-24s  %-24s  %-24s  %s\n", static_cast<long long>(t.id),
                std::string(storage::to_string(t.role)).c_str(), t.created_at.c_str(),
                t.last_used_at.value_or("never").c_str(), t.revoked_at.value_or("-").c_str(),
                t.name.c_str());
  }
  return 0;
}

int run_token_revoke(const TokenOptions& o) {
  auto archive = open_archive(o);
  TokenAdmin admin(*archive);
  try {
    const auto t = admin.revoke(o.id);
    archive->audit().append({0, storage::now_rfc3339(), cli_actor(), "", "token revoke",
                             "tokens/" + std::to_string(o.id), 200,
                             std::string(storage::to_string(t.role)) + " " + t.name});
    std::cerr << "revoked " << storage::to_string(t.role) << " token '" << t.name << "' (id "
              << t.id << "); requests with it are refused from now on\n";
    return 0;
  } catch (const api::ApiError& e) {
    std::cerr << "shakelab: " << e.problem().detail << "\n";
    return e.problem().status == 404 ? 3 : 4;
  }
}

}  // namespace shakelab::server

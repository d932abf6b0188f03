// `shakelab archive prune` and `shakelab archive copy`: retention and migration between
// backends, run against the archive directly (a server may be running on it meanwhile).
#include <pwd.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "server/app/commands.hpp"
#include "server/config/config.hpp"
#include "storage/archive.hpp"
#include "storage/archive_copy.hpp"

namespace shakelab::server {
namespace fs = std::filesystem;

std::string cli_actor() {
  const passwd* pw = ::getpwuid(::geteuid());
  const char* user = pw != nullptr ? pw->pw_name : std::getenv("USER");
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return std::string("cli:") + (user != nullptr ? user : "?") + (host[0] ? "@" : "") + host;
}

std::string archive_url_of(const Config& cfg, const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return *flag;
  if (!cfg.server.archive.empty()) return cfg.server.archive;
  return "sqlite://" + fs::absolute(fs::path(cfg.server.data_dir) / "shakelab.db").string();
}

namespace {

Config config_of(const ArchiveOptions& o) {
  Config cfg = o.config_file.empty() ? Config{} : load_config(o.config_file);
  if (o.data_dir) cfg.server.data_dir = *o.data_dir;
  if (o.table_name) cfg.table.name = *o.table_name;
  return cfg;
}

// "3-7,9,12": the run ids of a prune, ascending, ranges joined (an audit entry stays short
// while naming every run).
std::string id_ranges(const std::vector<std::int64_t>& ids) {
  if (ids.empty()) return "none";
  std::string out;
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(ids[i]);
    if (j > i) out += "-" + std::to_string(ids[j]);
    i = j + 1;
  }
  return out;
}

std::string megabytes(std::int64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

}  // namespace

int run_archive_prune(const ArchiveOptions& o) {
  const Config cfg = config_of(o);
  storage::Archive archive(archive_url_of(cfg, o.archive), cfg.table.name);
  const auto cutoff = storage::to_rfc3339(std::chrono::system_clock::now() -
                                          std::chrono::hours(24) * o.older_than_days);
  const auto before = archive.stats();
  const auto now = storage::now_rfc3339();
  const auto removed = archive.runs().prune(cutoff, o.keep_approved, now);
  archive.audit().append(
      {0, now, cli_actor(), "", "archive prune", "runs " + id_ranges(removed.run_ids), 200,
       "signals of " + std::to_string(removed.runs) + " runs finished before " + cutoff +
           (o.keep_approved ? " (runs of the approved identification kept)" : "") + " deleted: " +
           std::to_string(removed.signals) + " signals, " + std::to_string(removed.stored_bytes) +
           " bytes stored (" + std::to_string(removed.raw_bytes) + " bytes raw) freed"});
  const auto after = archive.stats();
  std::cout << "pruned the signals of " << removed.runs << " runs of table '"
            << archive.table_name() << "' finished before " << cutoff
            << (o.keep_approved ? " (runs of the approved identification kept)" : "") << ": "
            << removed.signals << " signals, " << megabytes(removed.stored_bytes) << "; archive "
            << megabytes(before.database_bytes) << " -> " << megabytes(after.database_bytes)
            << " (a file shrinks only with VACUUM, its pages are reused)\n";
  return 0;
}

int run_archive_check(const ArchiveOptions& o) {
  const Config cfg = config_of(o);
  storage::Archive archive(archive_url_of(cfg, o.archive), cfg.table.name);
  const auto result = archive.integrity_check(o.full ? storage::IntegrityDepth::kFull
                                                     : storage::IntegrityDepth::kQuick);
  const auto stats = archive.stats();
  std::cout << archive.database().location() << ": " << stats.runs << " runs, " << stats.signals
            << " signals, " << megabytes(stats.database_bytes) << "\n";
  if (result != "ok") {
    std::cout << result << "\n";
    std::cerr << "shakelab: the archive has problems (above)\n";
    return 1;
  }
  std::cout << "ok" << (o.full ? " (every signal and spectrum decoded)" : "") << "\n";
  return 0;
}

int run_archive_copy(const ArchiveOptions& o) {
  auto from = storage::open_database(o.from);
  auto to = storage::open_database(o.to);
  const auto report = storage::copy_archive(*from, *to);
  std::printf("%-26s %10s %10s  %s\n", "table", "source", "copy", "sha-256 (source)");
  for (std::size_t i = 0; i < report.source.size(); ++i) {
    const auto& s = report.source[i];
    const auto& d = report.destination[i];
    std::printf("%-26s %10lld %10lld  %s%s\n", s.table.c_str(), static_cast<long long>(s.rows),
                static_cast<long long>(d.rows), s.sha256.c_str(), s == d ? "" : "  MISMATCH");
  }
  if (!report.verified()) {
    std::cerr << "shakelab: the copy in " << o.to << " differs from " << o.from
              << " (see MISMATCH above)\n";
    return 1;
  }
  std::cout << "copied and verified: " << o.from << " -> " << o.to << "\n";
  return 0;
}

}  // namespace shakelab::server

// shakelab: the lab service (serve), the paper's reproduction (reproduce), token management.
#include <cstdlib>
#include <iostream>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "engine/enum_tables.hpp"
#include "server/app/commands.hpp"

int main(int argc, char** argv) {
  using namespace shakelab::server;
  CLI::App app{
      "ShakeLab: a shake-table test-lab service. It owns a 10 kHz controller engine over a\n"
      "simulated servo-hydraulic plant (or hardware behind the same interface) and serves\n"
      "specifications, identifications, runs and live telemetry over REST and WebSocket.",
      "shakelab"};
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  shakelab serve --config config/shakelab.jsonc\n"
      "  shakelab serve --port 9090 --data-dir /tmp/lab --pace realtime --log-level debug\n"
      "  shakelab reproduce --out out/reproduce --seeds 3\n"
      "  shakelab token create --role operator --name campaign-bot --data-dir data\n"
      "  shakelab token list --data-dir data\n"
      "  shakelab archive prune --older-than 365 --keep-approved\n"
      "  shakelab archive check --full\n"
      "  shakelab archive copy --from sqlite:///srv/lab/shakelab.db --to "
      "postgresql://shakelab@db:5432/shakelab\n"
      "  shakelab io-unit --listen 127.0.0.1:9500\n"
      "  shakelab version");

  ServeOptions serve;
  auto* s = app.add_subcommand(
      "serve", "Run the lab server on the simulated plant or on an I/O unit over UDP.");
  s->add_option("--config", serve.config_file, "Configuration file (JSON with comments)")
      ->check(CLI::ExistingFile);
  s->add_option("--bind", serve.bind, "Address to listen on (default 127.0.0.1)");
  s->add_option("--port", serve.port, "TCP port (default 8080; 0 picks a free port)")
      ->check(CLI::Range(0, 65535));
  s->add_option("--data-dir", serve.data_dir, "Directory for shakelab.db and engineer.token");
  s->add_option("--log-level", serve.log_level, "trace|debug|info|warn|error|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  s->add_option("--log-format", serve.log_format,
                "text | json (one JSON object per line, for log collectors)")
      ->check(CLI::IsMember({"text", "json"}));
  s->add_option("--pace", serve.pace, "fast (simulated time only) | realtime (10 kHz wall clock)")
      ->check(CLI::IsMember([] {
        std::vector<std::string> names;
        for (const auto& n : shakelab::rt::kPacingNames) names.emplace_back(n.name);
        return names;
      }()));
  s->add_option("--archive", serve.archive,
                "Archive URL: sqlite:///PATH (default DATA_DIR/shakelab.db) or "
                "postgresql://USER@HOST:PORT/DB, password from PGPASSFILE or ~/.pgpass");
  s->add_option("--table-name", serve.table_name,
                "This table's name in a shared archive (default table-1)");
  s->add_option("--plant", serve.plant,
                "simulated | udp://HOST:PORT (an I/O unit, e.g. shakelab io-unit; overrides "
                "plant.kind and plant.udp.unit)");
  s->add_option("--port-file", serve.port_file,
                "Write the port actually bound to this file (for tests using --port 0)");
  s->footer(
      "Examples:\n"
      "  shakelab serve                         # 127.0.0.1:8080, ./data, fast pacing\n"
      "  shakelab serve --config config/shakelab.jsonc --port 0 --port-file /tmp/port\n"
      "  shakelab serve --plant udp://127.0.0.1:9500   # after: shakelab io-unit\n"
      "The first start creates DATA_DIR/engineer.token (mode 0600) holding an engineer token.");

  auto reproduce = add_reproduce_subcommand(app);
  auto io_unit = add_io_unit_subcommand(app);

  TokenOptions tok;
  auto* t = app.add_subcommand("token", "Manage API tokens.");
  auto* tc = t->add_subcommand("create", "Create a token and print it once.");
  tc->add_option("--role", tok.role, "viewer|operator|engineer")
      ->required()
      ->check(CLI::IsMember({"viewer", "operator", "engineer"}));
  tc->add_option("--name", tok.name, "A name for the audit log");
  tc->add_option("--data-dir", tok.data_dir, "Data directory of the server (default: data)");
  tc->add_option("--config", tok.config_file,
                 "Configuration file giving the data directory or server.archive");
  tc->add_option("--archive", tok.archive,
                 "Archive URL (sqlite:///PATH or postgresql://USER@HOST:PORT/DB); a token is "
                 "valid on every table of its archive");
  tc->add_option("--table-name", tok.table_name, "The table named in the token's audit entry");
  t->require_subcommand(1);
  tc->footer(
      "Examples:\n  shakelab token create --role operator --name campaign-bot\n"
      "  shakelab token create --role engineer --name alice "
      "--archive postgresql://shakelab@db.lab:5432/shakelab");
  auto* tl = t->add_subcommand(
      "list", "List the tokens (names, roles, created, last used, revoked), never their values.");
  tl->add_option("--data-dir", tok.data_dir, "Data directory of the server (default: data)");
  tl->add_option("--config", tok.config_file, "Configuration file giving the data directory");
  tl->add_option("--archive", tok.archive, "Archive URL (sqlite:///PATH or postgresql://...)");
  auto* tr =
      t->add_subcommand("revoke", "Revoke a token at once (not the last active engineer token).");
  tr->add_option("id", tok.id, "Token id (from token list)")
      ->required()
      ->check(CLI::PositiveNumber);
  tr->add_option("--data-dir", tok.data_dir, "Data directory of the server (default: data)");
  tr->add_option("--config", tok.config_file, "Configuration file giving the data directory");
  tr->add_option("--archive", tok.archive, "Archive URL (sqlite:///PATH or postgresql://...)");
  tr->footer("Example:\n  shakelab token list && shakelab token revoke 3");

  ArchiveOptions arc;
  auto* ar = app.add_subcommand("archive", "Retention and migration of the archive.");
  auto* ap = ar->add_subcommand(
      "prune",
      "Delete the signals of this table's runs finished more than DAYS ago (the runs, "
      "their metrics and the audit trail stay).");
  ap->add_option("--older-than", arc.older_than_days, "Age in days")
      ->required()
      ->check(CLI::Range(0, 36500));
  ap->add_flag("--keep-approved", arc.keep_approved,
               "Keep the runs made with the table's currently approved identification");
  ap->add_option("--config", arc.config_file, "Configuration file (server.archive, table.name)")
      ->check(CLI::ExistingFile);
  ap->add_option("--archive", arc.archive,
                 "sqlite:///PATH or postgresql://USER@HOST:PORT/DB (password: PGPASSFILE)");
  ap->add_option("--data-dir", arc.data_dir, "Data directory of an SQLite archive");
  ap->add_option("--table-name", arc.table_name, "The table whose runs to prune");
  ap->footer(
      "Example:\n  shakelab archive prune --older-than 365 --keep-approved "
      "--config /etc/shakelab.jsonc");
  auto* acp = ar->add_subcommand(
      "copy",
      "Copy a whole archive into an empty one (SQLite <-> PostgreSQL), verified by row "
      "counts and SHA-256 checksums of every table.");
  acp->add_option("--from", arc.from, "Source archive URL")->required();
  acp->add_option("--to", arc.to, "Destination archive URL (must be empty)")->required();
  acp->footer(
      "Example:\n  shakelab archive copy --from sqlite:///srv/lab/data/shakelab.db "
      "--to postgresql://shakelab@db.lab:5432/shakelab");
  auto* ack = ar->add_subcommand(
      "check",
      "Check the archive's consistency: the backend's own check (SQLite integrity and foreign "
      "keys; PostgreSQL checksum failures, invalid indexes, amcheck when installed) and the "
      "links between records. Exit 1 when a problem is found.");
  ack->add_flag("--full", arc.full, "Also decode every stored signal and spectrum");
  ack->add_option("--config", arc.config_file, "Configuration file (server.archive)")
      ->check(CLI::ExistingFile);
  ack->add_option("--archive", arc.archive, "sqlite:///PATH or postgresql://USER@HOST:PORT/DB");
  ack->add_option("--data-dir", arc.data_dir, "Data directory of an SQLite archive");
  ack->footer("Example:\n  shakelab archive check --full --archive sqlite:///srv/lab/shakelab.db");
  ar->require_subcommand(1);
  app.add_subcommand("version", "Print the version.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (app.got_subcommand("serve")) return run_serve(serve);
    if (app.got_subcommand("reproduce")) return reproduce();
    if (app.got_subcommand("io-unit")) return io_unit();
    if (tc->parsed()) return run_token_create(tok);
    if (tl->parsed()) return run_token_list(tok);
    if (tr->parsed()) return run_token_revoke(tok);
    if (ap->parsed()) return run_archive_prune(arc);
    if (acp->parsed()) return run_archive_copy(arc);
    if (ack->parsed()) return run_archive_check(arc);
    if (app.got_subcommand("version")) {
      std::cout << "shakelab " << SHAKELAB_VERSION << "\n";
      return 0;
    }
  } catch (const std::exception& e) {
    std::cerr << "shakelab: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

#include <memory>

#include <CLI/CLI.hpp>

#include "server/app/commands.hpp"
#include "server/reproduce/reproduce.hpp"

namespace shakelab::server {

std::function<int()> add_reproduce_subcommand(CLI::App& app) {
  auto* r = app.add_subcommand(
      "reproduce",
      "Run the paper's Section 4 end to end (identification without and with noise, the four\n"
      "FL+TVC scenarios, the classical method) and compare with the paper's Table 2.");
  auto opts = std::make_shared<reproduce::ReproduceOptions>();
  reproduce::add_reproduce_options(*r, *opts);
  r->footer(
      "Writes DIR/results.json, DIR/csv/*.csv and DIR/figures/*.png.\n"
      "Examples:\n"
      "  shakelab reproduce --out out/reproduce\n"
      "  shakelab reproduce --out out/seeds --seeds 5");
  return [opts] { return reproduce::run_reproduce(*opts); };
}

}  // namespace shakelab::server

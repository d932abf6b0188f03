#include <iostream>

#include <CLI/CLI.hpp>

#include "server/app/commands.hpp"

namespace shakelab::server {

std::function<int()> add_reproduce_subcommand(CLI::App& app) {
  auto* r = app.add_subcommand("reproduce",
                               "Run the paper's Section 4 end to end and compare with Table 2.");
  r->footer("Examples:\n  shakelab reproduce --out out/reproduce\n  shakelab reproduce --seeds 5");
  return [] {
    std::cerr << "reproduce: not available yet\n";
    return 2;
  };
}

}  // namespace shakelab::server

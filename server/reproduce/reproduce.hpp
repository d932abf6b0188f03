#pragma once
/// @file `shakelab reproduce`: the paper's Section 4 end to end on the simulated plant
/// (engine/experiments/paper_section4), a paper-vs-ShakeLab table on stdout, DIR/results.json
/// in the shape of issue 4, CSVs for the figures under DIR/csv/, and the PNG figures drawn by
/// scripts/plot_reproduce.py (Debian's matplotlib) when python3 and the script are present.
#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace shakelab::server::reproduce {

struct ReproduceOptions {
  std::string out_dir = "out/reproduce";
  int seeds = 1;                ///< N > 1: every figure also carries "spread" {min, max}
  std::uint64_t base_seed = 1;  ///< repetition i uses seed base_seed + i
  bool plots = true;            ///< run the plotting script after writing the CSVs
  bool csv = true;              ///< write the figure CSVs (first repetition)
  /// The plotting script; empty: SHAKELAB_SOURCE_DIR/scripts/plot_reproduce.py.
  std::string plot_script;
  std::string python = "/usr/bin/python3";
  /// Shortened run for tests: identification blocks and reference duration (0: the paper's).
  int identification_blocks = 0;
  double block_duration_s = 0.0;
  double reference_duration_s = 0.0;
  bool quiet = false;  ///< no table on stdout
  /// Also run the robustness table of issue 8 (other buildings, sine sweep, earthquake-like
  /// record, noise on; paper-faithful vs improved). --no-robustness turns it off.
  bool robustness = true;
};

/// Adds --out, --seeds, --seed, --no-plots, --no-csv to an existing `reproduce` subcommand,
/// bound to `opts` (which must outlive parsing).
void add_reproduce_options(CLI::App& sub, ReproduceOptions& opts);

/// Runs the reproduction and writes the outputs. Returns 0 on success, 1 if results could not
/// be written, 3 if an acceptance figure of issue 4 was missed (the files are still written).
/// Throws std::invalid_argument on bad options.
int run_reproduce(const ReproduceOptions& opts);

}  // namespace shakelab::server::reproduce

#pragma once
/// @file Line plots as inline SVG for the run report: linear or logarithmic axes with ticks,
/// series drawn as paths, tolerance bands as filled areas, a legend. The page loads nothing:
/// every plot is markup in the page. Labels are escaped (report/html.hpp).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace shakelab::server::report {

/// One plotted line. Points that are not finite (or not positive on a log axis) break it.
struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::string color = "#1f77b4";
  bool dashed = false;
};

/// A filled band between lo(x) and hi(x), e.g. a tolerance band.
struct Band {
  std::string label;
  std::vector<double> x;
  std::vector<double> lo;
  std::vector<double> hi;
  std::string color = "#2ca02c";
};

struct Axis {
  std::string label;  ///< with its unit, e.g. "frequency [Hz]"
  bool log = false;
};

struct Plot {
  std::string id;  ///< the svg element's id (plain ASCII chosen by the report)
  std::string title;
  Axis x;
  Axis y;
  std::vector<Band> bands;
  std::vector<Series> series;
  /// A log y axis shows at most this many decades below the data's maximum (0: all).
  double log_y_decades = 0.0;
  int width_px = 880;
  int height_px = 300;
};

/// The plot as an `<svg class="plot">` element. Each series is a `<path class="series">` with
/// `data-points` (the points drawn); each band a `<path class="band">`. A plot with no
/// drawable point says so in its frame instead.
[[nodiscard]] std::string render_svg(const Plot& plot);

/// The indices of y to plot: all of them when there are at most 2 * buckets, else each of
/// `buckets` equal runs' minimum and maximum in order, so peaks survive the decimation of a long
/// time history.
[[nodiscard]] std::vector<std::size_t> envelope_indices(std::span<const double> y,
                                                        std::size_t buckets);

}  // namespace shakelab::server::report

#include "server/report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "server/report/html.hpp"

namespace shakelab::server::report {
namespace {

constexpr double kLeft = 72, kRight = 16, kTop = 30, kBottom = 44;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v, bool log) {
    if (!std::isfinite(v) || (log && v <= 0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
};

// Where a value sits on an axis: log10 on a log axis.
double axis_value(double v, bool log) { return log ? std::log10(v) : v; }

bool drawable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

// A range that shows: a flat or one-point range is widened, a linear one padded by 5 %.
Range padded(Range r, bool log) {
  if (log) {
    if (r.hi <= r.lo * 1.0001) r = {r.lo / 2, r.hi * 2};
    return r;
  }
  double span = r.hi - r.lo;
  if (span <= 1e-300 * std::max(1.0, std::abs(r.hi))) {
    const double d = r.hi == 0 ? 1.0 : std::abs(r.hi) * 0.1;
    return {r.lo - d, r.hi + d};
  }
  return {r.lo - 0.05 * span, r.hi + 0.05 * span};
}

std::vector<double> ticks(const Range& r, bool log) {
  std::vector<double> t;
  if (log) {
    const int d0 = static_cast<int>(std::floor(std::log10(r.lo)));
    const int d1 = static_cast<int>(std::ceil(std::log10(r.hi)));
    const bool fine = d1 - d0 <= 2;
    for (int d = d0; d <= d1 && d - d0 < 40; ++d) {
      for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
        const double v = m * std::pow(10.0, d);
        if (v >= r.lo * 0.9999 && v <= r.hi * 1.0001) t.push_back(v);
      }
    }
    return t;
  }
  const double raw = (r.hi - r.lo) / 5;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
  for (double v = std::ceil(r.lo / step) * step; v <= r.hi + step * 1e-9 && t.size() < 20;
       v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

struct Frame {
  Range xr, yr;
  bool xlog, ylog;
  double w, h;
  [[nodiscard]] double sx(double x) const {
    const double a = axis_value(xr.lo, xlog), b = axis_value(xr.hi, xlog);
    return kLeft + (axis_value(x, xlog) - a) / (b - a) * w;
  }
  [[nodiscard]] double sy(double y) const {
    const double a = axis_value(yr.lo, ylog), b = axis_value(yr.hi, ylog);
    const double v = std::clamp((axis_value(y, ylog) - a) / (b - a), -0.05, 1.05);
    return kTop + (1.0 - v) * h;
  }
};

// The path of one line; a non-drawable point ends a segment. Returns the points drawn.
std::size_t line_path(const Frame& f, const std::vector<double>& x, const std::vector<double>& y,
                      std::string& d) {
  std::size_t drawn = 0;
  bool pen = false;
  const std::size_t n = std::min(x.size(), y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!drawable(x[i], f.xlog) || !drawable(y[i], f.ylog)) {
      pen = false;
      continue;
    }
    d += pen ? 'L' : 'M';
    d += px(f.sx(x[i])) + ',' + px(f.sy(y[i]));
    pen = true;
    ++drawn;
  }
  return drawn;
}

}  // namespace

std::vector<std::size_t> envelope_indices(std::span<const double> y, std::size_t buckets) {
  const std::size_t n = y.size();
  std::vector<std::size_t> out;
  if (buckets == 0 || n <= 2 * buckets) {
    for (std::size_t i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  out.reserve(2 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t i0 = b * n / buckets, i1 = (b + 1) * n / buckets;
    std::size_t lo = i0, hi = i0;
    for (std::size_t i = i0; i < i1; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    out.push_back(std::min(lo, hi));
    out.push_back(std::max(lo, hi));
  }
  return out;
}

std::string render_svg(const Plot& p) {
  Frame f;
  f.xlog = p.x.log;
  f.ylog = p.y.log;
  f.w = p.width_px - kLeft - kRight;
  f.h = p.height_px - kTop - kBottom;
  for (const auto& s : p.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!drawable(s.x[i], f.xlog) || !drawable(s.y[i], f.ylog)) continue;
      f.xr.add(s.x[i], f.xlog);
      f.yr.add(s.y[i], f.ylog);
    }
  }
  for (const auto& b : p.bands) {
    for (std::size_t i = 0; i < b.x.size() && i < b.lo.size() && i < b.hi.size(); ++i) {
      if (!drawable(b.x[i], f.xlog)) continue;
      f.xr.add(b.x[i], f.xlog);
      f.yr.add(b.lo[i], f.ylog);
      f.yr.add(b.hi[i], f.ylog);
    }
  }
  const std::string W = std::to_string(p.width_px), H = std::to_string(p.height_px);
  std::string o = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" id=\"" + escape(p.id) +
                  "\" width=\"" + W + "\" height=\"" + H + "\" viewBox=\"0 0 " + W + ' ' + H +
                  "\" role=\"img\" aria-label=\"" + escape(p.title) + "\">";
  o += "<text class=\"title\" x=\"" + px(kLeft) + "\" y=\"18\">" + escape(p.title) + "</text>";
  o += "<rect class=\"frame\" x=\"" + px(kLeft) + "\" y=\"" + px(kTop) + "\" width=\"" + px(f.w) +
       "\" height=\"" + px(f.h) + "\"/>";
  if (f.xr.empty() || f.yr.empty()) {
    o += "<text class=\"nodata\" x=\"" + px(kLeft + f.w / 2) + "\" y=\"" + px(kTop + f.h / 2) +
         "\" text-anchor=\"middle\">no data to plot</text></svg>";
    return o;
  }
  // A linear x axis spans the data exactly (time from start to end); the others are padded.
  if (f.xlog || !(f.xr.hi > f.xr.lo)) f.xr = padded(f.xr, f.xlog);
  if (f.ylog && p.log_y_decades > 0)
    f.yr.lo = std::max(f.yr.lo, f.yr.hi * std::pow(10.0, -p.log_y_decades));
  f.yr = padded(f.yr, f.ylog);
  // Grid and tick labels.
  for (double t : ticks(f.xr, f.xlog)) {
    const std::string x = px(f.sx(t));
    o += "<line class=\"grid\" x1=\"" + x + "\" y1=\"" + px(kTop) + "\" x2=\"" + x + "\" y2=\"" +
         px(kTop + f.h) + "\"/><text class=\"tick\" x=\"" + x + "\" y=\"" + px(kTop + f.h + 14) +
         "\" text-anchor=\"middle\">" + number(t, 3) + "</text>";
  }
  for (double t : ticks(f.yr, f.ylog)) {
    const std::string y = px(f.sy(t));
    o += "<line class=\"grid\" x1=\"" + px(kLeft) + "\" y1=\"" + y + "\" x2=\"" + px(kLeft + f.w) +
         "\" y2=\"" + y + "\"/><text class=\"tick\" x=\"" + px(kLeft - 4) + "\" y=\"" + y +
         "\" dy=\"4\" text-anchor=\"end\">" + number(t, 3) + "</text>";
  }
  o += "<text class=\"axis\" x=\"" + px(kLeft + f.w / 2) + "\" y=\"" + px(p.height_px - 6.0) +
       "\" text-anchor=\"middle\">" + escape(p.x.label) + "</text>";
  o += "<text class=\"axis\" transform=\"translate(14 " + px(kTop + f.h / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">" + escape(p.y.label) + "</text>";
  o += "<g class=\"data\"><clipPath id=\"" + escape(p.id) + "-clip\"><rect x=\"" + px(kLeft) +
       "\" y=\"" + px(kTop) + "\" width=\"" + px(f.w) + "\" height=\"" + px(f.h) +
       "\"/></clipPath><g clip-path=\"url(#" + escape(p.id) + "-clip)\">";
  for (const auto& b : p.bands) {
    std::string upper, lower;
    line_path(f, b.x, b.hi, upper);
    std::vector<double> rx(b.x.rbegin(), b.x.rend()), rlo(b.lo.rbegin(), b.lo.rend());
    const std::size_t drawn = line_path(f, rx, rlo, lower);
    if (upper.empty() || lower.empty()) continue;
    lower[0] = 'L';
    o += "<path class=\"band\" data-points=\"" + std::to_string(drawn) + "\" fill=\"" +
         escape(b.color) + "\" d=\"" + upper + lower + "Z\"/>";
  }
  for (const auto& s : p.series) {
    std::string d;
    const std::size_t drawn = line_path(f, s.x, s.y, d);
    if (drawn == 0) continue;
    o += "<path class=\"series\" data-points=\"" + std::to_string(drawn) + "\" stroke=\"" +
         escape(s.color) + "\"" + (s.dashed ? " stroke-dasharray=\"5 3\"" : "") + " d=\"" + d +
         "\"/>";
  }
  o += "</g></g>";
  // Legend, right-aligned on the title line.
  double x = p.width_px - kRight;
  std::string legend;
  for (auto it = p.series.rbegin(); it != p.series.rend(); ++it) {
    x -= 10 + 7.0 * static_cast<double>(it->label.size()) + 22;
    legend += "<line x1=\"" + px(x) + "\" y1=\"14\" x2=\"" + px(x + 18) + "\" y2=\"14\" stroke=\"" +
              escape(it->color) + "\" stroke-width=\"2\"" +
              (it->dashed ? " stroke-dasharray=\"5 3\"" : "") + "/><text class=\"legend\" x=\"" +
              px(x + 22) + "\" y=\"18\">" + escape(it->label) + "</text>";
  }
  for (const auto& b : p.bands) {
    x -= 10 + 7.0 * static_cast<double>(b.label.size()) + 22;
    legend += "<rect x=\"" + px(x) + "\" y=\"8\" width=\"18\" height=\"10\" fill=\"" +
              escape(b.color) + "\" class=\"band\"/><text class=\"legend\" x=\"" + px(x + 22) +
              "\" y=\"18\">" + escape(b.label) + "</text>";
  }
  o += "<g class=\"legend\">" + legend + "</g></svg>";
  return o;
}

}  // namespace shakelab::server::report

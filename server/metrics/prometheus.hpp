#pragma once
/// @file The one writer of the Prometheus text exposition format (version 0.0.4) behind
/// /metrics: the loop and table (lab/views), the I/O link (lab/link_views), HTTP requests
/// (http/request_metrics) and the archive (export/archive_routes) all write through it, so
/// HELP/TYPE lines, label quoting and number formatting are written once. Not real-time code.
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "engine/rt/loop_stats.hpp"

namespace shakelab::server::metrics {

class PrometheusText {
 public:
  /// Label name and value; the value is escaped (backslash, double quote, newline).
  using Labels = std::initializer_list<std::pair<std::string_view, std::string_view>>;

  /// Starts a metric family: `# HELP name help` (when help is given) and `# TYPE name type`.
  void family(std::string_view name, std::string_view type, std::string_view help = {});

  /// One sample line `name{labels} value`; integers print as integers, doubles as iostreams
  /// do by default (6 significant digits).
  template <class T>
  requires std::is_arithmetic_v<T>
  void sample(std::string_view name, Labels labels, T value) {
    write_name(name, labels);
    o_ << value << '\n';
  }
  template <class T>
  requires std::is_arithmetic_v<T>
  void sample(std::string_view name, T value) { sample(name, {}, value); }

  /// A family of one sample.
  template <class T>
  requires std::is_arithmetic_v<T>
  void counter(std::string_view name, T value, std::string_view help = {}) {
    family(name, "counter", help);
    sample(name, value);
  }
  template <class T>
  requires std::is_arithmetic_v<T>
  void gauge(std::string_view name, T value, std::string_view help = {}) {
    family(name, "gauge", help);
    sample(name, value);
  }

  /// A latency summary in seconds: quantiles 0.5, 0.99, 0.999 and 1 (the exact maximum), and
  /// `name_count`.
  void summary(std::string_view name, const rt::LatencySummary& s, std::string_view help = {});

  /// The text written so far.
  [[nodiscard]] std::string str() const { return o_.str(); }

 private:
  void write_name(std::string_view name, Labels labels);
  std::ostringstream o_;
};

}  // namespace shakelab::server::metrics

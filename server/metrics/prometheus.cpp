#include "server/metrics/prometheus.hpp"

namespace shakelab::server::metrics {

void PrometheusText::family(std::string_view name, std::string_view type, std::string_view help) {
  if (!help.empty()) o_ << "# HELP " << name << ' ' << help << '\n';
  o_ << "# TYPE " << name << ' ' << type << '\n';
}

void PrometheusText::write_name(std::string_view name, Labels labels) {
  o_ << name;
  if (labels.size() == 0) {
    o_ << ' ';
    return;
  }
  char sep = '{';
  for (const auto& [key, value] : labels) {
    o_ << sep << key << "=\"";
    // The exposition format's three escapes: a label value is any UTF-8 text.
    for (const char c : value) {
      if (c == '\\') {
        o_ << "\\\\";
      } else if (c == '"') {
        o_ << "\\\"";
      } else if (c == '\n') {
        o_ << "\\n";
      } else {
        o_ << c;
      }
    }
    o_ << '"';
    sep = ',';
  }
  o_ << "} ";
}

void PrometheusText::summary(std::string_view name, const rt::LatencySummary& s,
                             std::string_view help) {
  family(name, "summary", help);
  sample(name, {{"quantile", "0.5"}}, s.p50_s);
  sample(name, {{"quantile", "0.99"}}, s.p99_s);
  sample(name, {{"quantile", "0.999"}}, s.p999_s);
  sample(name, {{"quantile", "1"}}, s.max_s);
  o_ << name << "_count " << s.count << '\n';
}

}  // namespace shakelab::server::metrics

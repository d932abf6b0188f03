#include "server/report/html.hpp"

#include <cmath>
#include <cstdio>

#include "api/utf8.hpp"

namespace shakelab::server::report {

std::string escape(std::string_view text) {
  const std::string valid = api::to_valid_utf8(text);
  std::string out;
  out.reserve(valid.size() + valid.size() / 8);
  for (const char c : valid) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v, int significant) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

std::string number(const std::optional<double>& v, int significant) {
  return v ? number(*v, significant) : "n/a";
}

}  // namespace shakelab::server::report

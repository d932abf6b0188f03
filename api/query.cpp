#include "api/query.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "api/json_body.hpp"
#include "api/problem.hpp"
#include "api/utf8.hpp"

namespace shakelab::api {
namespace {

std::string field_of(std::string_view name) { return "query." + printable(name, 64); }

[[noreturn]] void fail(std::string_view name, const std::string& message) {
  throw validation(field_of(name), field_of(name) + message);
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// Percent-decodes one name or value; false on a malformed escape.
bool decode(std::string_view in, std::string& out) {
  out.clear();
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (c == '+') {
      out += ' ';
    } else if (c == '%') {
      if (i + 2 >= in.size()) return false;
      const int h = hex_value(in[i + 1]);
      const int l = hex_value(in[i + 2]);
      if (h < 0 || l < 0) return false;
      out += static_cast<char>(h * 16 + l);
      i += 2;
    } else {
      out += c;
    }
  }
  return true;
}

bool has_control(std::string_view s) noexcept {
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7F) return true;
  return false;
}

std::string shown(std::string_view v) { return "'" + printable(v, 64) + "'"; }

}  // namespace

Query Query::parse(std::string_view raw) {
  Query q;
  std::size_t pos = 0;
  while (pos <= raw.size()) {
    std::size_t amp = raw.find('&', pos);
    if (amp == std::string_view::npos) amp = raw.size();
    const std::string_view part = raw.substr(pos, amp - pos);
    pos = amp + 1;
    if (part.empty()) continue;
    const std::size_t eq = part.find('=');
    std::string name, value;
    const std::string_view raw_name = part.substr(0, eq);
    if (!decode(raw_name, name) || name.empty() || !is_valid_utf8(name) || has_control(name)) {
      throw validation("query", "query: parameter name " + shown(raw_name) +
                                    " is not a valid, percent-encoded UTF-8 name");
    }
    const std::string_view raw_value =
        eq == std::string_view::npos ? std::string_view() : part.substr(eq + 1);
    if (!decode(raw_value, value)) fail(name, ": malformed %-escape in " + shown(raw_value));
    if (!is_valid_utf8(value)) fail(name, ": the value is not valid UTF-8");
    if (has_control(value)) fail(name, ": the value holds a control character");
    q.items_.emplace_back(std::move(name), std::move(value));
  }
  return q;
}

void Query::allow_only(const std::vector<std::string>& allowed) const {
  for (const auto& [name, _] : items_) {
    bool known = false;
    for (const auto& a : allowed) known = known || a == name;
    if (known) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    if (name == "token") {
      fail(name,
           ": the token goes in the Authorization header (Bearer) on REST routes; "
           "?token= is accepted on the telemetry WebSocket only");
    }
    fail(name, ": unknown parameter (allowed here: " + (list.empty() ? "none" : list) + ")");
  }
}

bool Query::has(std::string_view name) const {
  for (const auto& [n, _] : items_)
    if (n == name) return true;
  return false;
}

std::optional<std::string> Query::get(std::string_view name) const {
  std::optional<std::string> found;
  int count = 0;
  for (const auto& [n, v] : items_) {
    if (n != name) continue;
    ++count;
    if (!found) found = v;
  }
  if (count > 1) {
    fail(name, " is given " + std::to_string(count) + " times; give it once");
  }
  if (found && found->empty()) fail(name, " is empty; give a value or leave the parameter out");
  return found;
}

std::optional<std::int64_t> Query::integer(std::string_view name, std::int64_t lo,
                                           std::int64_t hi) const {
  const auto v = get(name);
  if (!v) return std::nullopt;
  const std::string range =
      " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + " (digits only)";
  std::int64_t out = 0;
  bool digits = true;
  for (char c : *v) digits = digits && c >= '0' && c <= '9';
  const auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (!digits || ec != std::errc() || p != v->data() + v->size() || out < lo || out > hi) {
    fail(name, " = " + shown(*v) + range);
  }
  return out;
}

std::optional<double> Query::number(std::string_view name, double lo, double hi) const {
  const auto v = get(name);
  if (!v) return std::nullopt;
  // Plain decimal only: strtod would also take "1e9", "inf", "nan", "0x10" and leading blanks.
  std::size_t dots = 0;
  bool ok = !v->empty() && v->front() != '.' && v->back() != '.';
  for (char c : *v) {
    if (c == '.')
      ++dots;
    else
      ok = ok && c >= '0' && c <= '9';
  }
  double out = 0.0;
  if (ok && dots <= 1 && v->size() <= 32) {
    const auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
    ok = ec == std::errc() && p == v->data() + v->size() && std::isfinite(out);
  } else {
    ok = false;
  }
  if (!ok || !(out > lo) || !(out <= hi)) {
    fail(name, " = " + shown(*v) + " must be a decimal number in (" + fmt_num(lo) + ", " +
                   fmt_num(hi) + "]");
  }
  return out;
}

std::optional<std::string> Query::one_of(std::string_view name,
                                         std::initializer_list<std::string_view> choices) const {
  const auto v = get(name);
  if (!v) return std::nullopt;
  std::string list;
  for (auto c : choices) {
    if (c == *v) return v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  fail(name, " = " + shown(*v) + ": expected one of " + list);
}

std::optional<std::vector<std::string>> Query::list_of(
    std::string_view name, const std::vector<std::string>& choices) const {
  const auto v = get(name);
  if (!v) return std::nullopt;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ",") + c;
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= v->size()) {
    std::size_t end = v->find(',', start);
    if (end == std::string::npos) end = v->size();
    const std::string item = v->substr(start, end - start);
    start = end + 1;
    bool known = false;
    for (const auto& c : choices) known = known || c == item;
    if (!known) {
      fail(name, ": " + (item.empty() ? std::string("empty name") : "unknown name " + shown(item)) +
                     " (available: " + list + ")");
    }
    for (const auto& o : out) {
      if (o == item) fail(name, ": " + shown(item) + " is given twice; name each once");
    }
    out.push_back(item);
  }
  return out;
}

std::optional<std::int64_t> parse_positive_digits(std::string_view text) noexcept {
  if (text.empty() || text.size() > 19) return std::nullopt;
  for (char c : text)
    if (c < '0' || c > '9') return std::nullopt;
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || v < 1) return std::nullopt;
  return v;
}

std::int64_t parse_id(std::string_view text, std::string_view resource) {
  if (auto v = parse_positive_digits(text)) return *v;
  throw not_found(std::string(resource) + " '" + printable(text, 64) + "' does not exist");
}

Pagination parse_pagination(const Query& q) {
  Pagination p;
  if (auto v = q.integer("limit", 1, 500)) p.limit = static_cast<int>(*v);
  // SQLite takes a 64-bit offset; 2^53 keeps it exact in any JSON client.
  if (auto v = q.integer("offset", 0, std::int64_t{1} << 53)) p.offset = *v;
  return p;
}

const std::vector<std::string>& run_signal_names() {
  static const std::vector<std::string> names{"aref", "a", "err", "x", "dp", "ysp", "u"};
  return names;
}

SignalQuery parse_signal_query(const Query& q, const std::vector<std::string>& available) {
  SignalQuery s;
  std::vector<std::string> choices{"t"};
  choices.insert(choices.end(), available.begin(), available.end());
  if (auto names = q.list_of("names", choices)) {
    s.names = std::move(*names);
  } else {
    s.names = available;
  }
  if (auto d = q.integer("decimate", 1, 1'000'000)) s.decimate = static_cast<int>(*d);
  if (auto f = q.one_of("format", {"json", "csv"})) s.csv = *f == "csv";
  return s;
}

}  // namespace shakelab::api

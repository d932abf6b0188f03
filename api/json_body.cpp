#include "api/json_body.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "api/problem.hpp"

namespace shakelab::api {
namespace {

using nlohmann::json;

std::string type_name(const json& v) {
  if (v.is_number()) return "number";
  if (v.is_string()) return "string";
  if (v.is_boolean()) return "boolean";
  if (v.is_array()) return "array";
  if (v.is_object()) return "object";
  return "null";
}

[[noreturn]] void wrong_type(const json& v, std::string_view pointer, std::string_view expected) {
  throw validation(std::string(pointer), std::string(pointer) + ": expected " +
                                             std::string(expected) + ", got " + type_name(v));
}

bool is_non_finite_token(const json& v) {
  if (!v.is_string()) return false;
  const auto& s = v.get_ref<const std::string&>();
  return s == "NaN" || s == "Infinity" || s == "-Infinity";
}

double number_of(const json& v, std::string_view pointer) {
  if (is_non_finite_token(v)) {
    throw validation(std::string(pointer), std::string(pointer) + " = " + v.get<std::string>() +
                                               ": only finite numbers are accepted");
  }
  if (!v.is_number()) wrong_type(v, pointer, "number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) {
    throw validation(std::string(pointer),
                     std::string(pointer) + ": only finite numbers are accepted");
  }
  return d;
}

template <class I>
I integer_of(const json& v, std::string_view pointer) {
  if (v.is_number_integer()) {
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u <= static_cast<std::uint64_t>(std::numeric_limits<I>::max())) return static_cast<I>(u);
    } else {
      const auto s = v.get<std::int64_t>();
      if (s >= 0 || std::numeric_limits<I>::is_signed) {
        if (static_cast<long double>(s) >=
                static_cast<long double>(std::numeric_limits<I>::min()) &&
            static_cast<long double>(s) <=
                static_cast<long double>(std::numeric_limits<I>::max())) {
          return static_cast<I>(s);
        }
      }
    }
    throw validation(std::string(pointer),
                     std::string(pointer) + " = " + v.dump() + ": integer out of range");
  }
  // 16.0 is accepted as 16: clients in languages without an integer type send that.
  const double d = number_of(v, pointer);
  if (std::floor(d) != d) {
    throw validation(std::string(pointer),
                     std::string(pointer) + " = " + fmt_num(d) + ": expected an integer");
  }
  if (d < static_cast<double>(std::numeric_limits<I>::min()) ||
      d > static_cast<double>(std::numeric_limits<I>::max())) {
    throw validation(std::string(pointer),
                     std::string(pointer) + " = " + fmt_num(d) + ": integer out of range");
  }
  return static_cast<I>(d);
}

// Rewrites bare NaN / Infinity / -Infinity outside strings into quoted strings.
std::string quote_non_finite(std::string_view body, bool& changed) {
  std::string out;
  out.reserve(body.size() + 16);
  bool in_string = false;
  changed = false;
  for (std::size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    if (in_string) {
      out.push_back(c);
      if (c == '\\' && i + 1 < body.size()) {
        out.push_back(body[++i]);
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out.push_back(c);
      continue;
    }
    for (std::string_view tok :
         {std::string_view("-Infinity"), std::string_view("Infinity"), std::string_view("NaN")}) {
      if (body.substr(i, tok.size()) == tok) {
        out += '"';
        out += tok;
        out += '"';
        i += tok.size() - 1;
        changed = true;
        goto next;
      }
    }
    out.push_back(c);
  next:;
  }
  return out;
}

}  // namespace

std::string fmt_num(double value) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, res.ptr);
}

void throw_required(std::string_view pointer) {
  throw validation(std::string(pointer), std::string(pointer) + " is required");
}

json parse_body(std::string_view body) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) return json();
  try {
    return json::parse(body.begin(), body.end());
  } catch (const json::parse_error& first) {
    bool changed = false;
    const std::string fixed = quote_non_finite(body, changed);
    if (changed) {
      try {
        return json::parse(fixed);
      } catch (const json::parse_error&) {
        // Report the error against the original body below.
      }
    }
    // nlohmann's byte is 1-based and points past the offending character.
    const std::size_t byte = first.byte > 0 ? first.byte - 1 : 0;
    std::string what = first.what();
    const auto pos = what.find("syntax error");
    throw malformed_json(pos == std::string::npos ? what : what.substr(pos), byte);
  }
}

std::string join_pointer(std::string_view base, std::string_view key) {
  std::string out(base);
  out += '/';
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string join_pointer(std::string_view base, std::size_t index) {
  return std::string(base) + "/" + std::to_string(index);
}

const json* find(const json& root, std::string_view pointer) {
  const json* cur = &root;
  std::size_t pos = 0;
  while (pos < pointer.size()) {
    // pointer[pos] == '/'
    const std::size_t next = pointer.find('/', pos + 1);
    const std::size_t end = next == std::string_view::npos ? pointer.size() : next;
    std::string key;
    for (std::size_t i = pos + 1; i < end; ++i) {
      if (pointer[i] == '~' && i + 1 < end) {
        key += pointer[i + 1] == '1' ? '/' : '~';
        ++i;
      } else {
        key += pointer[i];
      }
    }
    if (cur->is_null()) return nullptr;
    const std::string parent(pointer.substr(0, pos));
    if (cur->is_array()) {
      std::size_t idx = 0;
      auto [p, ec] = std::from_chars(key.data(), key.data() + key.size(), idx);
      if (ec != std::errc() || p != key.data() + key.size() || idx >= cur->size()) return nullptr;
      cur = &(*cur)[idx];
    } else {
      if (!cur->is_object()) wrong_type(*cur, parent.empty() ? "/" : parent, "object");
      auto it = cur->find(key);
      if (it == cur->end()) return nullptr;
      cur = &*it;
    }
    pos = end;
  }
  return cur;
}

bool absent(const json& root, std::string_view pointer) {
  const json* v = find(root, pointer);
  return v == nullptr || v->is_null();
}

void expect_object(const json& root, std::string_view pointer) {
  const json* v = find(root, pointer);
  if (v == nullptr || v->is_null()) return;
  if (!v->is_object()) wrong_type(*v, pointer.empty() ? "/" : pointer, "object");
}

void reject_unknown_keys(const json& root, std::string_view pointer,
                         std::initializer_list<std::string_view> allowed) {
  expect_object(root, pointer);
  const json* v = find(root, pointer);
  if (v == nullptr || !v->is_object()) return;
  for (const auto& [key, _] : v->items()) {
    bool known = false;
    for (auto a : allowed) known = known || a == key;
    if (!known) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const std::string field = join_pointer(pointer, key);
      throw validation(field, field + ": unknown field (allowed here: " + list + ")");
    }
  }
}

std::string one_of(const json& root, std::string_view pointer,
                   std::initializer_list<std::string_view> choices, std::string_view fallback) {
  auto v = optional<std::string>(root, pointer);
  if (!v) return std::string(fallback);
  std::string list;
  for (auto c : choices) {
    if (c == *v) return *v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  throw validation(std::string(pointer),
                   std::string(pointer) + " = \"" + *v + "\": expected one of " + list);
}

template <>
double convert<double>(const json& v, std::string_view pointer) {
  return number_of(v, pointer);
}
template <>
int convert<int>(const json& v, std::string_view pointer) {
  return integer_of<int>(v, pointer);
}
template <>
std::int64_t convert<std::int64_t>(const json& v, std::string_view pointer) {
  return integer_of<std::int64_t>(v, pointer);
}
template <>
std::uint64_t convert<std::uint64_t>(const json& v, std::string_view pointer) {
  return integer_of<std::uint64_t>(v, pointer);
}
template <>
bool convert<bool>(const json& v, std::string_view pointer) {
  if (!v.is_boolean()) wrong_type(v, pointer, "boolean");
  return v.get<bool>();
}
template <>
std::string convert<std::string>(const json& v, std::string_view pointer) {
  if (!v.is_string()) wrong_type(v, pointer, "string");
  return v.get<std::string>();
}
template <>
std::vector<double> convert<std::vector<double>>(const json& v, std::string_view pointer) {
  if (!v.is_array()) wrong_type(v, pointer, "array of numbers");
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    out.push_back(number_of(v[i], join_pointer(pointer, i)));
  }
  return out;
}
template <>
json convert<json>(const json& v, std::string_view) {
  return v;
}

}  // namespace shakelab::api

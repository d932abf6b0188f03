#include "api/json_body.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <set>

#include "api/problem.hpp"
#include "api/utf8.hpp"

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

/// Builds the DOM like nlohmann's own SAX DOM parser while keeping the JSON Pointer of the
/// value being read, so that every error (a number that overflows a double, a bare NaN, an
/// ill-formed UTF-8 string, a duplicate key, nesting too deep) names its field.
class PointerSax {
 public:
  explicit PointerSax(json& root) : dom_(root, false) {}

  bool null() { return leaf() && dom_.null(); }
  bool boolean(bool v) { return leaf() && dom_.boolean(v); }
  bool number_integer(json::number_integer_t v) { return leaf() && dom_.number_integer(v); }
  bool number_unsigned(json::number_unsigned_t v) { return leaf() && dom_.number_unsigned(v); }
  bool number_float(json::number_float_t v, const json::string_t& s) {
    return leaf() && dom_.number_float(v, s);
  }
  bool string(json::string_t& v) { return leaf() && dom_.string(v); }
  bool binary(json::binary_t& v) { return leaf() && dom_.binary(v); }
  bool start_object(std::size_t n) { return open(false) && dom_.start_object(n); }
  bool start_array(std::size_t n) { return open(true) && dom_.start_array(n); }
  bool end_object() { return close() && dom_.end_object(); }
  bool end_array() { return close() && dom_.end_array(); }
  bool key(json::string_t& k) {
    Frame& f = frames_.back();
    f.key = k;
    f.awaiting_key = false;
    if (!f.keys.insert(k).second) {
      error_ = validation(pointer(), pointer() + ": the key is given twice");
      return false;
    }
    return dom_.key(k);
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) {
    position_ = position;
    last_token_ = last_token;
    id_ = ex.id;
    message_ = ex.what();
    return false;
  }

  /// Set when the SAX callbacks themselves refused the document (duplicate key, depth).
  std::optional<ApiError> error_;
  std::size_t position_ = 0;
  std::string last_token_;
  int id_ = 0;
  std::string message_;

  /// Pointer of the value being read ("" = the root); of the object when a key is awaited.
  std::string pointer() const {
    std::string p;
    for (const auto& f : frames_) {
      if (f.array) {
        p = join_pointer(p, f.index);
      } else if (!f.awaiting_key) {
        p = join_pointer(p, f.key);
      }
    }
    return p;
  }
  bool awaiting_key() const { return !frames_.empty() && frames_.back().awaiting_key; }

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;  ///< arrays: index of the value being read
    std::string key;        ///< objects: key of the value being read
    bool awaiting_key = true;
    std::set<std::string> keys;
  };
  static constexpr std::size_t kMaxDepth = 64;

  bool leaf() {
    done_value();
    return true;
  }
  bool open(bool array) {
    if (frames_.size() >= kMaxDepth) {
      error_ =
          bad_request_at(pointer(), "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
      return false;
    }
    frames_.push_back(Frame{array, 0, {}, !array, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    done_value();
    return true;
  }
  void done_value() {
    if (frames_.empty()) return;
    Frame& f = frames_.back();
    if (f.array) {
      ++f.index;
    } else {
      f.awaiting_key = true;
    }
  }
  static ApiError bad_request_at(const std::string& field, const std::string& what) {
    ApiError e = malformed_json(what, 0);
    e.problem().detail = (field.empty() ? "/" : field) + ": " + what;
    e.problem().errors.push_back({field.empty() ? "/" : field, e.problem().detail});
    return e;
  }

  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::vector<Frame> frames_;
};

bool starts_with_non_finite(std::string_view s) {
  for (std::string_view tok :
       {"NaN", "Infinity", "-Infinity", "+Infinity", "-NaN", "nan", "inf", "-inf"}) {
    if (s.substr(0, tok.size()) == tok) return true;
  }
  return false;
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
  json root;
  PointerSax sax(root);
  if (json::sax_parse(body.begin(), body.end(), &sax)) return root;
  if (sax.error_) throw *sax.error_;
  std::string field = sax.pointer();
  if (field.empty()) field = "/";
  // nlohmann's byte is 1-based and points past the offending character.
  const std::size_t byte = sax.position_ > 0 ? sax.position_ - 1 : 0;
  if (sax.id_ == 406) {
    // A number beyond the range of a double (1e999): well-formed JSON, a value out of range.
    throw validation(field, field + " = " + printable(sax.last_token_, 64) +
                                ": the number is out of range (beyond +/-1.8e308)");
  }
  std::string what = sax.message_;
  const auto pos = what.find("syntax error");
  what = pos == std::string::npos ? what : what.substr(pos);
  // Name the place: the value being read, or the object whose key could not be read.
  const std::size_t token_start =
      sax.position_ >= sax.last_token_.size() ? sax.position_ - sax.last_token_.size() : 0;
  if (starts_with_non_finite(body.substr(std::min(token_start, body.size())))) {
    what =
        "bare NaN/Infinity is not JSON (RFC 8259); send a finite number, or leave the field "
        "out";
  } else if (what.find("UTF-8") != std::string::npos) {
    what = (sax.awaiting_key() ? "a key is not valid UTF-8: " : "the string is not valid UTF-8: ") +
           what;
  }
  ApiError e = malformed_json(printable(what, 200), byte);
  e.problem().errors.push_back({field, field + ": " + printable(what, 200)});
  throw e;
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

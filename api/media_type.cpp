#include "api/media_type.hpp"

#include <cctype>

namespace shakelab::api {
namespace {

// tchar of RFC 9110 section 5.6.2.
bool is_tchar(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (std::isalnum(u) && u < 0x80) return true;
  switch (c) {
    case '!':
    case '#':
    case '$':
    case '%':
    case '&':
    case '\'':
    case '*':
    case '+':
    case '-':
    case '.':
    case '^':
    case '_':
    case '`':
    case '|':
    case '~':
      return true;
    default:
      return false;
  }
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

class Cursor {
 public:
  explicit Cursor(std::string_view s) : s_(s) {}
  bool done() const { return i_ >= s_.size(); }
  char peek() const { return s_[i_]; }
  void skip_ows() {
    while (!done() && (peek() == ' ' || peek() == '\t')) ++i_;
  }
  std::string_view token() {
    const std::size_t start = i_;
    while (!done() && is_tchar(peek())) ++i_;
    return s_.substr(start, i_ - start);
  }
  bool consume(char c) {
    if (done() || peek() != c) return false;
    ++i_;
    return true;
  }
  /// quoted-string with quoted-pair; qdtext excludes controls other than HTAB.
  std::optional<std::string> quoted() {
    std::string out;
    while (!done()) {
      const auto c = static_cast<unsigned char>(s_[i_++]);
      if (c == '"') return out;
      if (c == '\\') {
        if (done()) return std::nullopt;
        out += s_[i_++];
      } else if ((c < 0x20 && c != '\t') || c == 0x7F) {
        return std::nullopt;
      } else {
        out += static_cast<char>(c);
      }
    }
    return std::nullopt;
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

}  // namespace

std::optional<MediaType> parse_media_type(std::string_view value) {
  Cursor c(value);
  c.skip_ows();
  MediaType mt;
  const auto type = c.token();
  if (type.empty() || !c.consume('/')) return std::nullopt;
  const auto subtype = c.token();
  if (subtype.empty()) return std::nullopt;
  mt.type = lower(type);
  mt.subtype = lower(subtype);
  for (;;) {
    c.skip_ows();
    if (c.done()) return mt;
    if (!c.consume(';')) return std::nullopt;
    c.skip_ows();
    if (c.done()) return mt;  // a trailing ';' is tolerated, as browsers send it
    const auto name = c.token();
    if (name.empty() || !c.consume('=')) return std::nullopt;
    std::string v;
    if (c.consume('"')) {
      auto q = c.quoted();
      if (!q) return std::nullopt;
      v = std::move(*q);
    } else {
      v = std::string(c.token());
      if (v.empty()) return std::nullopt;
    }
    mt.parameters.emplace_back(lower(name), std::move(v));
  }
}

bool is_json_media_type(std::string_view value) {
  const auto mt = parse_media_type(value);
  if (!mt || mt->type != "application") return false;
  const bool json =
      mt->subtype == "json" || (mt->subtype.size() > 5 && mt->subtype.ends_with("+json"));
  if (!json) return false;
  for (const auto& [name, v] : mt->parameters) {
    if (name == "charset" && lower(v) != "utf-8") return false;
  }
  return true;
}

}  // namespace shakelab::api

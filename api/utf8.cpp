#include "api/utf8.hpp"

#include <algorithm>

namespace shakelab::api {
namespace {

/// Length of the well-formed sequence starting at text[i], or 0 when it is ill-formed; in that
/// case `bad` is the length of the maximal subpart to replace (at least 1).
std::size_t sequence_length(std::string_view text, std::size_t i, std::size_t& bad) noexcept {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = b(i);
  bad = 1;
  if (c < 0x80) return 1;
  std::size_t need = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // range of the second byte (Table 3-7 of Unicode)
  if (c >= 0xC2 && c <= 0xDF) {
    need = 1;
  } else if (c >= 0xE0 && c <= 0xEF) {
    need = 2;
    if (c == 0xE0) lo = 0xA0;  // no overlong 3-byte forms
    if (c == 0xED) hi = 0x9F;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    need = 3;
    if (c == 0xF0) lo = 0x90;  // no overlong 4-byte forms
    if (c == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
  } else {
    return 0;  // 0x80..0xC1, 0xF5..0xFF never start a character
  }
  for (std::size_t k = 1; k <= need; ++k) {
    if (i + k >= text.size()) {
      bad = k;
      return 0;
    }
    const unsigned char t = b(i + k);
    const unsigned char l = k == 1 ? lo : 0x80;
    const unsigned char h = k == 1 ? hi : 0xBF;
    if (t < l || t > h) {
      bad = k;
      return 0;
    }
  }
  return need + 1;
}

}  // namespace

std::size_t first_invalid_utf8(std::string_view text) noexcept {
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t bad = 0;
    const std::size_t n = sequence_length(text, i, bad);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

bool is_valid_utf8(std::string_view text) noexcept {
  return first_invalid_utf8(text) == std::string_view::npos;
}

std::string to_valid_utf8(std::string_view text) {
  if (is_valid_utf8(text)) return std::string(text);
  std::string out;
  out.reserve(text.size() + 8);
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t bad = 0;
    const std::size_t n = sequence_length(text, i, bad);
    if (n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER
      i += bad;
    }
  }
  return out;
}

std::string printable(std::string_view text, std::size_t max_bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  const std::string valid = to_valid_utf8(text);
  std::string out;
  out.reserve(std::min(valid.size(), max_bytes) + 4);
  std::size_t i = 0;
  while (i < valid.size()) {
    const auto c = static_cast<unsigned char>(valid[i]);
    std::size_t bad = 0;
    const std::size_t n = c < 0x80 ? 1 : sequence_length(valid, i, bad);
    const bool control = c < 0x20 || c == 0x7F;
    const std::size_t width = control ? 4 : n;
    if (out.size() + width > max_bytes) {
      out += "...";
      return out;
    }
    if (control) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    } else {
      out.append(valid, i, n);
    }
    i += n;
  }
  return out;
}

}  // namespace shakelab::api

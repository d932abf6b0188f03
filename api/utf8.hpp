#pragma once
/// @file UTF-8 checks for text that crosses the server's boundary. Every string copied from a
/// request (path, query, headers, body strings) into a response, a log line or the archive
/// passes through here: where the contract can name a field it is refused (is_valid_utf8),
/// elsewhere it is repaired (to_valid_utf8). Follows RFC 3629: no overlong forms, no
/// surrogates (U+D800..U+DFFF), nothing above U+10FFFF. Pure functions; not real-time code.
#include <cstddef>
#include <string>
#include <string_view>

namespace shakelab::api {

/// True when `text` is well-formed UTF-8 (RFC 3629).
[[nodiscard]] bool is_valid_utf8(std::string_view text) noexcept;

/// Byte offset of the first ill-formed sequence, or std::string_view::npos when there is none.
[[nodiscard]] std::size_t first_invalid_utf8(std::string_view text) noexcept;

/// `text` with every maximal ill-formed subsequence replaced by U+FFFD (the Unicode / WHATWG
/// "maximal subpart" rule), so the result is always valid UTF-8. Valid input comes back as is.
[[nodiscard]] std::string to_valid_utf8(std::string_view text);

/// Text safe to show in a message or a log line: valid UTF-8, C0/DEL control characters
/// written as \xNN, and cut to at most `max_bytes` bytes (on a character boundary, with "..."
/// appended) so a 60 KB path cannot flood a log.
[[nodiscard]] std::string printable(std::string_view text, std::size_t max_bytes = 256);

}  // namespace shakelab::api

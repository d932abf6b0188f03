#pragma once
/// @file Content-Type parsing per RFC 9110 section 8.3.1: `type "/" subtype *( OWS ";" OWS
/// name "=" ( token / quoted-string ) )`, type, subtype and parameter names case-insensitive.
/// Not real-time code.
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shakelab::api {

struct MediaType {
  std::string type;     ///< lower-cased, e.g. "application"
  std::string subtype;  ///< lower-cased, e.g. "json" or "problem+json"
  std::vector<std::pair<std::string, std::string>> parameters;  ///< names lower-cased
};

/// Parses a Content-Type value; nullopt when it is not a well-formed media type.
[[nodiscard]] std::optional<MediaType> parse_media_type(std::string_view value);

/// True for application/json and application/<anything>+json whose charset, if given, is
/// utf-8 (RFC 8259 section 8.1: JSON exchanged between systems is UTF-8).
[[nodiscard]] bool is_json_media_type(std::string_view value);

}  // namespace shakelab::api

#pragma once
/// @file Strict reading of JSON request bodies. Every error is an ApiError naming the field by
/// its JSON Pointer: 400 for a body that is not JSON, 422 for a well-formed body with a missing
/// field, a wrong type, a non-finite number or an unknown key. Not real-time code.
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace shakelab::api {

/// Parses a request body. An empty (or all-blank) body parses as `null`, which the readers
/// treat as an empty object. Every refusal names the field by JSON Pointer in `errors`:
/// - 400 malformed-json (with the byte offset) for anything that is not JSON, including a bare
///   `NaN`, `Infinity` or `-Infinity` token (what Python's json.dumps writes), a string or key
///   that is not valid UTF-8, a key given twice in one object, and nesting deeper than 64;
/// - 422 validation for a number beyond the range of a double (`1e999`).
/// Every string of the result is therefore valid UTF-8.
[[nodiscard]] nlohmann::json parse_body(std::string_view body);

/// "/reference" + "band_hz" -> "/reference/band_hz" (RFC 6901 escaping of ~ and /).
[[nodiscard]] std::string join_pointer(std::string_view base, std::string_view key);
[[nodiscard]] std::string join_pointer(std::string_view base, std::size_t index);

/// The value at `pointer` ("" = root), or nullptr when it (or a parent) is absent. A parent that
/// exists but is not an object -> 422 "expected object" at the parent.
[[nodiscard]] const nlohmann::json* find(const nlohmann::json& root, std::string_view pointer);

/// True when the value at pointer is absent or null.
[[nodiscard]] bool absent(const nlohmann::json& root, std::string_view pointer);

/// 422 unless the value at pointer is an object (a missing or null value passes: optional
/// blocks). The root may be null (empty body).
void expect_object(const nlohmann::json& root, std::string_view pointer);

/// 422 naming the first key of the object at pointer that is not in `allowed`.
void reject_unknown_keys(const nlohmann::json& root, std::string_view pointer,
                         std::initializer_list<std::string_view> allowed);

/// 422 "<pointer> is required".
[[noreturn]] void throw_required(std::string_view pointer);

/// Converts one value (already found) to T, 422 at `pointer` on a wrong type or a non-finite
/// number. T is one of: double, int, std::int64_t, std::uint64_t, bool, std::string,
/// std::vector<double>, nlohmann::json.
template <class T>
[[nodiscard]] T convert(const nlohmann::json& value, std::string_view pointer);
template <>
double convert<double>(const nlohmann::json&, std::string_view);
template <>
int convert<int>(const nlohmann::json&, std::string_view);
template <>
std::int64_t convert<std::int64_t>(const nlohmann::json&, std::string_view);
template <>
std::uint64_t convert<std::uint64_t>(const nlohmann::json&, std::string_view);
template <>
bool convert<bool>(const nlohmann::json&, std::string_view);
template <>
std::string convert<std::string>(const nlohmann::json&, std::string_view);
template <>
std::vector<double> convert<std::vector<double>>(const nlohmann::json&, std::string_view);
template <>
nlohmann::json convert<nlohmann::json>(const nlohmann::json&, std::string_view);

/// Required field: absent or null -> 422 "is required".
template <class T>
[[nodiscard]] T require(const nlohmann::json& root, std::string_view pointer) {
  const nlohmann::json* v = find(root, pointer);
  if (v == nullptr || v->is_null()) {
    throw_required(pointer);
  }
  return convert<T>(*v, pointer);
}

/// Optional field: absent or null -> nullopt.
template <class T>
[[nodiscard]] std::optional<T> optional(const nlohmann::json& root, std::string_view pointer) {
  const nlohmann::json* v = find(root, pointer);
  if (v == nullptr || v->is_null()) return std::nullopt;
  return convert<T>(*v, pointer);
}

/// Optional field with a default.
template <class T>
[[nodiscard]] T value_or(const nlohmann::json& root, std::string_view pointer, T fallback) {
  auto v = optional<T>(root, pointer);
  return v ? std::move(*v) : std::move(fallback);
}

/// Optional string that must be one of `choices` (422 listing them).
[[nodiscard]] std::string one_of(const nlohmann::json& root, std::string_view pointer,
                                 std::initializer_list<std::string_view> choices,
                                 std::string_view fallback);

/// Number formatting for messages: shortest form that round-trips ("6000", "0.02", "1e-09").
[[nodiscard]] std::string fmt_num(double value);

}  // namespace shakelab::api

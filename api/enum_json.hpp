#pragma once
/// @file Request fields and archived JSON naming an enum value, read through the enum's one name
/// table (engine/enum_names.hpp); JSON is written with enum_name(e). No enum is spelled twice:
/// its table next to its declaration serves JSON, logs, Prometheus labels and parsing alike.
///
/// Deliberately no nlohmann::adl_serializer for named enums: nlohmann serialises any enum it has
/// no serializer for as its integer, so a translation unit that missed the include would write
/// `"reason": 1` without a diagnostic. Writing enum_name(e) cannot go wrong that way.
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/json_body.hpp"
#include "api/problem.hpp"
#include "engine/enum_names.hpp"

namespace shakelab::api {

/// "h1, h2, hv, auto": the names of E in table order (the list a 422 gives).
template <NamedEnum E>
[[nodiscard]] std::string enum_choices() {
  std::string list;
  for (const auto& n : enum_names(E{})) list += (list.empty() ? "" : ", ") + std::string(n.name);
  return list;
}

/// An optional request string naming a value of E: none when absent or null, 422 at `pointer`
/// listing the names when it is not a string or names none (the message api::one_of gives).
template <NamedEnum E>
[[nodiscard]] std::optional<E> optional_enum(const nlohmann::json& root, std::string_view pointer) {
  const auto v = optional<std::string>(root, pointer);
  if (!v) return std::nullopt;
  if (const auto e = enum_from_name<E>(*v)) return *e;
  throw validation(std::string(pointer), std::string(pointer) + " = \"" + *v +
                                             "\": expected one of " + enum_choices<E>());
}

/// optional_enum() with `fallback` when absent.
template <NamedEnum E>
[[nodiscard]] E enum_field(const nlohmann::json& root, std::string_view pointer, E fallback) {
  return optional_enum<E>(root, pointer).value_or(fallback);
}

/// An archived (trusted) JSON value naming a value of E; `fallback` when it is absent, not a
/// string or names none (an archive written by an older version).
template <NamedEnum E>
[[nodiscard]] E archived_enum(const nlohmann::json& object, const char* key, E fallback) {
  if (!object.is_object()) return fallback;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string()) return fallback;
  return enum_from_name<E>(it->template get_ref<const std::string&>()).value_or(fallback);
}

}  // namespace shakelab::api

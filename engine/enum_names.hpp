#pragma once
/// @file One name table per enum: the stable lower-case names an enum is known by outside the
/// engine (JSON, logs, Prometheus labels, archived records). An enum opts in with a constexpr
/// `enum_names(E)` overload in its own namespace returning its table (the engine's are in
/// engine/enum_tables.hpp and, for the I/O link, engine/io/io_enum_tables.hpp; the API's in
/// api/enum_tables.hpp; the server's table state in server/lab/job_scheduler.hpp); its
/// to_string, the API's JSON and parsers (api/enum_json.hpp) and the config all read that one
/// table.
/// Header only, no allocation: enum_name() is RT-safe.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <type_traits>

namespace shakelab {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The table of an enum of N values.
template <class E, std::size_t N>
using EnumNames = std::array<EnumName<E>, N>;

/// An enum with a name table (found by argument-dependent lookup).
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  enum_names(e);
};

/// The name of `e` in its table; "unknown" for a value outside it. RT-safe.
template <NamedEnum E>
[[nodiscard]] constexpr const char* enum_name(E e) noexcept {
  for (const auto& n : enum_names(e)) {
    if (n.value == e) return n.name;
  }
  return "unknown";
}

/// The value named `name` in E's table, or none.
template <NamedEnum E>
[[nodiscard]] constexpr std::optional<E> enum_from_name(std::string_view name) noexcept {
  for (const auto& n : enum_names(E{})) {
    if (name == n.name) return n.value;
  }
  return std::nullopt;
}

/// True when the table names every value 0..N-1 once, each with a distinct name (checked by
/// tests for every table).
template <NamedEnum E>
[[nodiscard]] constexpr bool enum_table_complete() noexcept {
  const auto& t = enum_names(E{});
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (static_cast<std::size_t>(t[i].value) != i) return false;
    for (std::size_t k = 0; k < i; ++k) {
      if (std::string_view(t[k].name) == t[i].name) return false;
    }
  }
  return true;
}

/// enum_table_complete() and the table ends at `last`, the enum's last enumerator (a value
/// appended without a name fails where its table is checked). Each table file static_asserts
/// it for every table it holds.
template <NamedEnum E>
[[nodiscard]] constexpr bool enum_table_complete_to(E last) noexcept {
  return enum_table_complete<E>() && enum_names(E{}).size() == static_cast<std::size_t>(last) + 1;
}

}  // namespace shakelab

#pragma once
// Checks every name table must pass (engine/enum_names.hpp), shared by the engine's and the
// API's table tests: each value's name reads back to the value, and strings that name no value
// (empty, another case, padded, a prefix, a value's number) are refused.
#include <cctype>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "engine/enum_names.hpp"

namespace shakelab::enum_checks {

template <NamedEnum E>
void expect_exact_round_trip() {
  const auto& table = enum_names(E{});
  ASSERT_GT(table.size(), 0u);
  for (const auto& n : table) {
    SCOPED_TRACE(n.name);
    const std::string name = n.name;
    EXPECT_EQ(enum_name(n.value), name);
    EXPECT_EQ(enum_from_name<E>(name), n.value);
    std::string upper = name;
    for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_EQ(enum_from_name<E>(upper), std::nullopt);
    EXPECT_EQ(enum_from_name<E>(" " + name), std::nullopt);
    EXPECT_EQ(enum_from_name<E>(name + " "), std::nullopt);
    EXPECT_EQ(enum_from_name<E>(name + std::string(1, '\0')), std::nullopt);
    if (name.size() > 1) EXPECT_EQ(enum_from_name<E>(name.substr(0, name.size() - 1)), std::nullopt);
    EXPECT_EQ(enum_from_name<E>(std::to_string(static_cast<int>(n.value))), std::nullopt);
  }
  EXPECT_EQ(enum_from_name<E>(""), std::nullopt);
  EXPECT_EQ(enum_from_name<E>("unknown"), std::nullopt);
  // A value outside the table (a corrupt byte) has a name that parses to nothing.
  EXPECT_STREQ(enum_name(static_cast<E>(table.size() + 7)), "unknown");
}

}  // namespace shakelab::enum_checks

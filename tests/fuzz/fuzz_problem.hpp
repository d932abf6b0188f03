#pragma once
// Shared by the libFuzzer targets of api/ parsers: the invariants every refusal must keep.
#include <string>

#include "api/problem.hpp"
#include "api/utf8.hpp"
#include "fuzz_support.hpp"

namespace shakelab::fuzz {

/// A refusal is a 4xx problem whose JSON serialises (valid UTF-8) and, when it is a 422,
/// names its fields.
inline void check_problem(const api::ApiError& e) {
  FUZZ_CHECK(e.status() >= 400 && e.status() < 500);
  const std::string text = api::to_json(e.problem()).dump();  // throws on invalid UTF-8
  FUZZ_CHECK(api::is_valid_utf8(text));
  if (e.status() == 422) FUZZ_CHECK(!e.problem().errors.empty());
}

}  // namespace shakelab::fuzz

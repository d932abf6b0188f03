// libFuzzer target (issue 16): the `?table=` of the listings (storage::parse_table_selector;
// table names from config and --table-name go through the same validate_table_name).
// Invariants: no crash, no exception but std::invalid_argument; the text is accepted exactly
// when it is "", "*" or 1..64 of A-Z a-z 0-9 . _ - (checked against this independent rule),
// and comes back unchanged; a refusal's message is printable ASCII (the problem+json body and
// the log take it as it is).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "storage/archive_url.hpp"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_table_selector: %s\n", what);
    std::abort();
  }
}

bool expected_valid(std::string_view s) {
  if (s.empty() || s == "*") return true;
  if (s.size() > 64) return false;
  static constexpr std::string_view kAllowed =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-";
  return s.find_first_not_of(kAllowed) == std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const bool valid = expected_valid(text);
  try {
    const auto selector = shakelab::storage::parse_table_selector(text);
    check(valid, "accepted an invalid selector");
    check(selector == text, "selector changed");
  } catch (const std::invalid_argument& e) {
    check(!valid, "refused a valid selector");
    const std::string_view message = e.what();
    check(!message.empty() && message.size() < 200, "refusal empty or unbounded");
    for (const char c : message) check(c >= 0x20 && c <= 0x7e, "refusal not printable ASCII");
  }
  return 0;
}

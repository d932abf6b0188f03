// libFuzzer target (issue 16): an archive location as `--archive` and `server.archive` give it
// (storage::parse_archive_url, which checks a PostgreSQL URL with libpq's own parser and opens
// nothing). Invariants: no crash, no exception but std::invalid_argument; an accepted
// PostgreSQL URL carries no password libpq would use; a refusal's message is printable ASCII
// and one of a fixed few, quoting at most the unknown scheme: it never repeats a password the
// text holds (it is logged and shown on the console).
#include <libpq-fe.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>

#include "storage/archive_url.hpp"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_archive_url: %s\n", what);
    std::abort();
  }
}

// The password libpq finds in `uri` ("" when none or not a URI it parses).
std::string password_in(const std::string& uri) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.c_str(), &error);
  PQfreemem(error);
  std::string out;
  for (const PQconninfoOption* o = options; o != nullptr && o->keyword != nullptr; ++o) {
    if (std::strcmp(o->keyword, "password") == 0 && o->val != nullptr) out = o->val;
  }
  PQconninfoFree(options);
  return out;
}

std::string refusal(const std::string& url) {
  try {
    shakelab::storage::parse_archive_url(url);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// A refusal without the unknown scheme it quotes (checked to be at most 16 characters + "...").
std::string without_scheme(std::string message) {
  const auto open = message.find("scheme '");
  const auto close = message.rfind("' (expected");
  if (open != std::string::npos && close != std::string::npos && close >= open + 8) {
    check(close - (open + 8) <= 19, "quoted scheme longer than 16 characters");
    message.erase(open + 8, close - (open + 8));
  }
  return message;
}

// Every refusal there is: nothing of the text after the scheme ever reaches a message.
const std::set<std::string>& fixed_refusals() {
  static const std::set<std::string> all = [] {
    std::set<std::string> out;
    const std::string samples[] = {
        "mysql://x", "postgresql://a:b@h/", "postgresql://[", "sqlite://",
        "",          std::string("a\0", 2)};
    for (const auto& url : samples) out.insert(without_scheme(refusal(url)));
    return out;
  }();
  return all;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string url(reinterpret_cast<const char*>(data), size);
  try {
    const auto where = shakelab::storage::parse_archive_url(url);
    check(!where.location.empty(), "accepted an empty location");
    check(where.location.find('\0') == std::string::npos, "accepted a NUL byte");
    if (where.dialect == shakelab::storage::Dialect::kPostgres) {
      check(password_in(where.location).empty(), "accepted a PostgreSQL URL with a password");
    }
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    for (const char c : message) check(c >= 0x20 && c <= 0x7e, "refusal not printable ASCII");
    check(fixed_refusals().count(without_scheme(message)) == 1,
          "refusal repeats more of the URL than its scheme");
  }
  return 0;
}

// libFuzzer target: the query, path-id, media-type and UTF-8 parsers of api/. Every input must
// be either accepted or refused with an ApiError (422 query.X / 404); anything else - a crash,
// an unexpected exception, an invalid UTF-8 message - is a finding.
#include <cstdint>
#include <string>
#include <string_view>

#include "api/media_type.hpp"
#include "api/problem.hpp"
#include "api/query.hpp"
#include "api/utf8.hpp"
#include "fuzz_problem.hpp"

using namespace shakelab;

namespace {

// RFC 9110 5.6.2: token = 1*tchar, with no upper-case letter left.
bool is_lower_token(std::string_view t) {
  static constexpr std::string_view kTchar =
      "!#$%&'*+-.^_`|~0123456789abcdefghijklmnopqrstuvwxyz";
  return !t.empty() && t.find_first_not_of(kTchar) == std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  // UTF-8: repair always yields valid text, and leaves valid text alone.
  const std::string fixed = api::to_valid_utf8(in);
  FUZZ_CHECK(api::is_valid_utf8(fixed));
  if (api::is_valid_utf8(in)) FUZZ_CHECK(fixed == in);
  FUZZ_CHECK(api::is_valid_utf8(api::printable(in, 64)));
  FUZZ_CHECK(api::printable(in, 64).size() <= 64 + 3);
  // Content-Type: a parsed media type is made of RFC 9110 tokens, lower-cased where the RFC
  // says case does not matter; is_json_media_type agrees with the parse.
  const auto media = api::parse_media_type(in);
  if (media) {
    for (const std::string* t : {&media->type, &media->subtype}) FUZZ_CHECK(is_lower_token(*t));
    for (const auto& [name, value] : media->parameters) FUZZ_CHECK(is_lower_token(name));
  }
  if (api::is_json_media_type(in)) {
    FUZZ_CHECK(media && media->type == "application");
    FUZZ_CHECK(media->subtype == "json" ||
               (media->subtype.size() > 5 && media->subtype.ends_with("+json")));
  }
  try {
    (void)api::parse_id(in, "run");
  } catch (const api::ApiError& e) {
    FUZZ_CHECK(e.status() == 404);
    fuzz::check_problem(e);
  }
  try {
    const auto q = api::Query::parse(in);
    for (const auto& [n, v] : q.items()) FUZZ_CHECK(api::is_valid_utf8(n) && api::is_valid_utf8(v));
    try {
      q.allow_only({"limit", "offset", "names", "decimate", "format", "spec_id"});
      (void)api::parse_pagination(q);
      (void)api::parse_signal_query(q);
      (void)q.integer("spec_id", 1, INT64_MAX);
      (void)q.number("rate_hz", 0.0, 1000.0);
    } catch (const api::ApiError& e) {
      FUZZ_CHECK(e.status() == 422);
      fuzz::check_problem(e);
    }
  } catch (const api::ApiError& e) {
    FUZZ_CHECK(e.status() == 422);
    fuzz::check_problem(e);
  }
  return 0;
}

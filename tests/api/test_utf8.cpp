// UTF-8 validation and repair (RFC 3629; U+FFFD per maximal subpart, Unicode 15 section 3.9).
#include <gtest/gtest.h>

#include "api/utf8.hpp"

namespace shakelab::api {
namespace {

TEST(Utf8, AcceptsWellFormedText) {
  for (const char* ok : {"", "plain ascii", "\xC3\xA9t\xC3\xA9", "\xE2\x82\xAC", "\xF0\x9F\x8C\x8A",
                         "\xEF\xBF\xBD", "\xF4\x8F\xBF\xBF", "\xED\x9F\xBF"}) {
    EXPECT_TRUE(is_valid_utf8(ok)) << ok;
    EXPECT_EQ(to_valid_utf8(ok), ok);
  }
}

TEST(Utf8, RefusesEveryIllFormedClass) {
  struct Case {
    std::string text;
    std::size_t first_bad;
  };
  const Case cases[] = {
      {"\xFF", 0},              // never a lead byte
      {"a\xFE\xFF", 1},         //
      {"\xC3\x28", 0},          // bad continuation
      {"\xC0\xAF", 0},          // overlong '/'
      {"\xE0\x80\xAF", 0},      // overlong 3-byte
      {"\xF0\x80\x80\xAF", 0},  // overlong 4-byte
      {"\xED\xA0\x80", 0},      // surrogate U+D800
      {"\xF4\x90\x80\x80", 0},  // above U+10FFFF
      {"ok\xE2\x82", 2},        // truncated at the end
      {"\x80", 0},              // lone continuation
      {std::string("a\0\xFF", 3), 2},
  };
  for (const auto& c : cases) {
    EXPECT_FALSE(is_valid_utf8(c.text));
    EXPECT_EQ(first_invalid_utf8(c.text), c.first_bad);
    EXPECT_TRUE(is_valid_utf8(to_valid_utf8(c.text)));
  }
}

TEST(Utf8, ReplacesMaximalSubparts) {
  // The Unicode standard's own example (Table 3-8): 61 F1 80 80 E1 80 C2 62 80 63 80 BF 64 ->
  // a FFFD FFFD FFFD b FFFD c FFFD FFFD d.
  const std::string in = "\x61\xF1\x80\x80\xE1\x80\xC2\x62\x80\x63\x80\xBF\x64";
  const std::string r = "\xEF\xBF\xBD";
  EXPECT_EQ(to_valid_utf8(in), "a" + r + r + r + "b" + r + "c" + r + r + "d");
  EXPECT_EQ(to_valid_utf8("\xC3\x28"), r + "(");
  EXPECT_EQ(to_valid_utf8("\xED\xA0\x80"), r + r + r);  // a surrogate is 3 subparts
}

TEST(Utf8, PrintableEscapesControlsAndCuts) {
  EXPECT_EQ(printable("a\nb\x7F"), "a\\x0ab\\x7f");
  EXPECT_EQ(printable("\xFF"), "\xEF\xBF\xBD");
  const std::string long_path(60000, 'x');
  const auto p = printable(long_path, 256);
  EXPECT_LE(p.size(), 259u);
  EXPECT_EQ(p.substr(p.size() - 3), "...");
  // Never cut inside a character.
  std::string euros;
  for (int i = 0; i < 100; ++i) euros += "\xE2\x82\xAC";
  EXPECT_TRUE(is_valid_utf8(printable(euros, 10)));
}

}  // namespace
}  // namespace shakelab::api

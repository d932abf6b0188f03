// Tokens: random, hashed with SHA-256 (checked against a known vector), compared in constant time.
#include <gtest/gtest.h>

#include <set>

#include "server/auth/tokens.hpp"

namespace shakelab::server {
namespace {

TEST(Tokens, Sha256KnownVector) {
  // FIPS 180-2 example "abc".
  EXPECT_EQ(hash_token("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Tokens, GeneratedTokensAreLongAndDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const auto t = generate_token();
    EXPECT_EQ(t.size(), 4u + 64u);
    EXPECT_EQ(t.rfind("slk_", 0), 0u);
    EXPECT_TRUE(seen.insert(t).second);
  }
}

TEST(Tokens, ConstantTimeEqual) {
  EXPECT_TRUE(constant_time_equal("abcd", "abcd"));
  EXPECT_FALSE(constant_time_equal("abcd", "abce"));
  EXPECT_FALSE(constant_time_equal("abcd", "abc"));
}

}  // namespace
}  // namespace shakelab::server

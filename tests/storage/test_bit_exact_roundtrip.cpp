// Spectra and signals come back bit for bit: -0.0, denormals, extremes, infinities, empty
// arrays. Bit patterns are compared, not values (0.0 == -0.0 would hide a sign loss).

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <vector>

#include "storage/archive.hpp"
#include "storage/blob.hpp"
#include "storage/errors.hpp"
#include "storage_test_support.hpp"

namespace shakelab::storage {
namespace {

class BitExactRoundTrip : public testing::BackendTest {};
SHAKELAB_BOTH_BACKENDS(BitExactRoundTrip);

using Lim = std::numeric_limits<double>;

std::vector<double> edge_values() {
  return {0.0,
          -0.0,
          1e308,
          -1e308,
          Lim::max(),
          Lim::lowest(),
          Lim::min(),         // smallest normal
          Lim::denorm_min(),  // smallest subnormal
          -Lim::denorm_min(),
          std::bit_cast<double>(std::uint64_t{0x000fffffffffffff}),  // largest subnormal
          Lim::epsilon(),
          1.0 + Lim::epsilon(),
          Lim::infinity(),
          -Lim::infinity(),
          0.1,
          -2.5e-300,
          3.141592653589793};
}

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i]))
        << "index " << i << ": " << a[i] << " vs " << b[i];
  }
}

void expect_same_bits(const std::vector<std::complex<double>>& a,
                      const std::vector<std::complex<double>>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i].real()), std::bit_cast<std::uint64_t>(b[i].real()))
        << "re, index " << i;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i].imag()), std::bit_cast<std::uint64_t>(b[i].imag()))
        << "im, index " << i;
  }
}

TEST(BlobEncoding, IsLittleEndianFloat64) {
  // 1.0 is 0x3ff0000000000000: little-endian puts 0xf0, 0x3f in the last two bytes.
  const auto bytes = encode_f64(std::vector<double>{1.0});
  ASSERT_EQ(bytes.size(), 8u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(bytes[i], std::byte{0});
  EXPECT_EQ(bytes[6], std::byte{0xf0});
  EXPECT_EQ(bytes[7], std::byte{0x3f});
  // Complex interleaves (re, im).
  const auto c = encode_c128(std::vector<std::complex<double>>{{1.0, -2.0}});
  ASSERT_EQ(c.size(), 16u);
  EXPECT_EQ(c[7], std::byte{0x3f});
  EXPECT_EQ(c[15], std::byte{0xc0});  // -2.0 = 0xc000000000000000
}

TEST(BlobEncoding, RejectsTruncatedBlobs) {
  const std::vector<std::byte> seven(7);
  EXPECT_THROW(decode_f64(seven), StorageError);
  const std::vector<std::byte> twenty_four(24);
  EXPECT_THROW(decode_c128(twenty_four), StorageError);
}

TEST_P(BitExactRoundTrip, RunSignals) {
  Archive archive(private_url());
  const auto spec = archive.specs().insert(testing::sample_spec());
  const auto run = archive.runs().insert(testing::sample_run(spec));
  archive.runs().mark_running(run, "2026-12-14T10:05:01.000Z");
  std::vector<double> ramp(10000);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = std::sin(0.001 * i) * 1e-3;
  const std::vector<Signal> signals{{"a", 1e-4, edge_values()}, {"x", 1e-4, ramp}, {"u", 2e-4, {}}};
  archive.runs().finish(run, testing::outcome(RunStatus::kCompleted, "2026-12-14T10:05:21.000Z"),
                        signals);

  const auto back = archive.runs().get_signals(run);  // by name: a, u, x
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].name, "a");
  expect_same_bits(back[0].samples, edge_values());
  EXPECT_EQ(back[1].name, "u");
  EXPECT_TRUE(back[1].samples.empty());
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back[1].dt_s), std::bit_cast<std::uint64_t>(2e-4));
  EXPECT_EQ(back[2].name, "x");
  expect_same_bits(back[2].samples, ramp);
}

TEST_P(BitExactRoundTrip, IdentificationSpectra) {
  Archive archive(private_url());
  auto& repo = archive.identifications();
  const auto id = repo.insert({"{}", "2026-12-14T09:00:00.000Z", "carol"});
  repo.mark_running(id, "2026-12-14T09:00:01.000Z");

  const auto edges = edge_values();
  std::vector<std::complex<double>> frf;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    frf.emplace_back(edges[i], edges[edges.size() - 1 - i]);
  }
  IdentificationResult result{"2026-12-14T09:05:00.000Z", "{}", "{}", {}};
  result.spectra.real["freq_hz"] = edges;
  result.spectra.real["coherence"] = {1.0, 0.5, -0.0};
  result.spectra.complex["frf"] = frf;
  result.spectra.complex["if"] = {};
  repo.complete(id, result);

  const auto back = repo.get_spectra(id);
  ASSERT_EQ(back.real.size(), 2u);
  ASSERT_EQ(back.complex.size(), 2u);
  expect_same_bits(back.real.at("freq_hz"), edges);
  expect_same_bits(back.real.at("coherence"), {1.0, 0.5, -0.0});
  expect_same_bits(back.complex.at("frf"), frf);
  EXPECT_TRUE(back.complex.at("if").empty());

  // Selecting by name returns only those asked for.
  const std::vector<std::string> names{"frf", "missing"};
  const auto some = repo.get_spectra(id, names);
  EXPECT_TRUE(some.real.empty());
  ASSERT_EQ(some.complex.size(), 1u);
  expect_same_bits(some.complex.at("frf"), frf);
}

}  // namespace
}  // namespace shakelab::storage

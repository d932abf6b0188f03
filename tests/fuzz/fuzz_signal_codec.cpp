// libFuzzer target: decoding an archived signal (storage/signal_codec, decode_signal) from
// bytes as a damaged or foreign archive row could hold them (a shared PostgreSQL archive is
// written by every table's server). The input's first byte picks the codec name (the four
// stored ones or an unknown one), the next two the stored sample count (0..65535), the rest
// is the blob. Invariants: a StorageError or exactly that many samples, never a crash or an
// allocation beyond the stated count; what decodes re-encodes with the same codec and decodes
// back bit for bit; and the input's bytes, read as doubles, survive encode_signal's choice of
// codec bit for bit (NaN payloads and -0.0 included).
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "storage/errors.hpp"
#include "storage/signal_codec.hpp"

namespace st = shakelab::storage;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  static constexpr std::string_view kCodecs[] = {st::kCodecRaw, st::kCodecZstd, st::kCodecShuffle,
                                                 st::kCodecDeltaShuffle, "zstd-unknown"};
  const std::string_view codec = kCodecs[data[0] % 5];
  const std::int64_t samples = data[1] | (data[2] << 8);
  const std::span<const std::byte> blob(reinterpret_cast<const std::byte*>(data + 3), size - 3);
  try {
    const auto out = st::decode_signal(codec, blob, samples);
    FUZZ_CHECK(out.size() == static_cast<std::size_t>(samples));
    const auto again = st::encode_signal(out, codec);
    FUZZ_CHECK(again.codec == codec);
    FUZZ_CHECK(same_bits(st::decode_signal(codec, again.bytes, samples), out));
  } catch (const st::StorageError&) {
  }
  std::vector<double> values(blob.size() / 8);
  if (!values.empty()) std::memcpy(values.data(), blob.data(), values.size() * 8);
  const auto best = st::encode_signal(values);
  FUZZ_CHECK(same_bits(
      st::decode_signal(best.codec, best.bytes, static_cast<std::int64_t>(values.size())), values));
  return 0;
}

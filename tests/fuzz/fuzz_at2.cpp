// libFuzzer target: the PEER NGA .AT2 parser. It either returns a record whose samples are
// finite and as many as NPTS, or throws At2Error; nothing else.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "api/at2.hpp"
#include "api/utf8.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  try {
    const auto rec = shakelab::api::parse_at2(in);
    FUZZ_CHECK(rec.npts >= 1 && rec.accel_m_s2.size() == rec.npts);
    FUZZ_CHECK(rec.dt_s > 0.0 && std::isfinite(rec.dt_s));
    for (double v : rec.accel_m_s2) FUZZ_CHECK(std::isfinite(v));
  } catch (const shakelab::api::At2Error& e) {
    // The message quotes the file: it must be valid UTF-8 once made so (the spec parser
    // embeds it in a problem).
    FUZZ_CHECK(shakelab::api::is_valid_utf8(shakelab::api::to_valid_utf8(e.what())));
  }
  return 0;
}

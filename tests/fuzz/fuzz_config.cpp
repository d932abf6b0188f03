// libFuzzer target: the configuration parser (JSON with comments). A config is either read and
// consistent (validate_config passes) or refused with std::runtime_error naming the key.
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "fuzz_support.hpp"
#include "server/config/config.hpp"
#include "server/config/io_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  try {
    const auto c = shakelab::server::parse_config(in, "fuzz.jsonc");
    shakelab::server::validate_config(c);
    FUZZ_CHECK(c.server.port >= 0 && c.server.port <= 65535);
    FUZZ_CHECK(c.server.request_timeout_s > 0 && c.server.request_timeout_s <= 3600);
    FUZZ_CHECK(c.server.max_connections >= 1);
    // What the composition root derives from it (no name resolution: that is UdpPlant's).
    const auto map = shakelab::server::channel_map(c);
    (void)shakelab::server::udp_plant_config(c);
    (void)map;
  } catch (const std::runtime_error&) {
  }
  return 0;
}

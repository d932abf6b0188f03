// libFuzzer target: a telemetry WebSocket client's message (api::parse_telemetry_client_message,
// `{"rate_hz": R}`, the only message a client sends; the session reads at most 4096 bytes of
// it). Invariants: a finite rate in (0, max] or a 4xx problem naming the field, in valid UTF-8.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "api/mapping.hpp"
#include "fuzz_problem.hpp"

using namespace shakelab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;  // WebSocketSession: read_message_max(4096)
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  constexpr double kMaxRateHz = 10000.0;
  try {
    const double r = api::parse_telemetry_client_message(in, kMaxRateHz);
    FUZZ_CHECK(std::isfinite(r) && r > 0.0 && r <= kMaxRateHz);
  } catch (const api::ApiError& e) {
    fuzz::check_problem(e);
  }
  return 0;
}

// libFuzzer target: a request body through parse_body and the identification parser, then the
// engine's own validation and the memory estimate: an accepted request must be one the engine
// takes (sysid::validate does not throw), so a 202 never leads to a job failing on its inputs.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "api/identification_request.hpp"
#include "api/json_body.hpp"
#include "engine/jobs/job_memory.hpp"
#include "engine/sysid/excitation.hpp"
#include "fuzz_problem.hpp"

using namespace shakelab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  const sysid::IdentificationSettings defaults;
  try {
    const auto body = api::parse_body(in);
    const auto r = api::parse_identification_request(body, defaults);
    sysid::validate(r.settings, 1e-4);  // throws std::invalid_argument: a finding
    const auto n = sysid::block_samples(r.settings, 1e-4);
    FUZZ_CHECK(std::llround(r.settings.duty_cycle * static_cast<double>(n)) >= 16);
    const auto mem = jobs::identification_memory(r.settings, 1e-4, 57002);
    FUZZ_CHECK(mem.peak_bytes >= mem.job_bytes && mem.job_bytes > 0);
    const auto again = api::parse_identification_request(api::to_json(r), defaults);
    FUZZ_CHECK(api::to_json(again) == api::to_json(r));
  } catch (const api::ApiError& e) {
    fuzz::check_problem(e);
  }
  return 0;
}

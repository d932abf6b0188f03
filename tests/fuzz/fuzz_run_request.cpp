// libFuzzer target: a request body through parse_body and the run-request parser. Accepted
// requests round-trip through their normalised JSON; refusals are 4xx problems naming fields.
#include <cstdint>
#include <string_view>

#include "api/json_body.hpp"
#include "api/run_request.hpp"
#include "fuzz_problem.hpp"

using namespace shakelab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  try {
    const auto body = api::parse_body(in);
    const auto r = api::parse_run_request(body);
    FUZZ_CHECK(r.spec_id >= 1);
    const auto again = api::parse_run_request(api::to_json(r));
    FUZZ_CHECK(again.spec_id == r.spec_id && again.identification_id == r.identification_id &&
               again.simulation == r.simulation && again.pace == r.pace);
  } catch (const api::ApiError& e) {
    fuzz::check_problem(e);
  }
  return 0;
}

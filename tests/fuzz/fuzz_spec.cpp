// libFuzzer target: a spec body through parse_body, parse_spec, the normalised round trip, and
// (for references short enough to build quickly) the engine's reference builder, the summary
// and the physics check. An accepted spec must round-trip exactly and, once its reference is
// checked, have a finite summary at least as long as its fades: a 201 never leads to a run
// that fails on its inputs.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string_view>

#include "api/engine_reference.hpp"
#include "api/job_budget.hpp"
#include "api/json_body.hpp"
#include "api/spec.hpp"
#include "fuzz_problem.hpp"
#include "server/lab/settings.hpp"

using namespace shakelab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  static const api::SpecLimits kLimits = server::lab::spec_limits(server::Config{});
  try {
    const auto body = api::parse_body(in);
    const auto spec = api::parse_spec(body, kLimits);
    const auto normalised = api::to_json(spec);
    FUZZ_CHECK(api::parse_spec(normalised, kLimits) == spec);
    (void)api::strip_bulky(normalised);
    const std::size_t samples = api::expected_reference_samples(spec, kLimits.dt_s);
    const auto shape = api::run_shape(spec, samples);
    (void)jobs::run_memory(shape, kLimits.dt_s, 57002);
    if (spec.reference && samples <= 40000) {
      FUZZ_CHECK(api::built_reference(spec, kLimits.dt_s, kLimits).a_m_s2.size() == samples);
      const auto summary = api::reference_summary(spec, kLimits.dt_s, kLimits);
      api::check_reference_physics(spec, summary, kLimits);
      FUZZ_CHECK(std::isfinite(summary.peak_accel_m_s2) &&
                 std::isfinite(summary.peak_displacement_m) &&
                 std::isfinite(summary.peak_velocity_m_s));
      FUZZ_CHECK(summary.duration_s >= kLimits.min_played_duration_s);
      FUZZ_CHECK(summary.peak_accel_m_s2 <= kLimits.max_accel_m_s2);
    }
  } catch (const api::ApiError& e) {
    fuzz::check_problem(e);
  } catch (const std::invalid_argument& e) {
    // The engine refused a reference the parser let through (the router answers 422 for it);
    // only acceptable where the parser cannot know, e.g. a random band holding no bin.
    const std::string w = e.what();
    if (w.find("holds no frequency bin") == std::string::npos)
      std::fprintf(stderr, "fuzz_spec: the engine refused an accepted spec: %s\n", w.c_str());
    FUZZ_CHECK(w.find("holds no frequency bin") != std::string::npos);
  }
  return 0;
}

#include "api/job_budget.hpp"

#include <cmath>

#include "api/problem.hpp"

namespace shakelab::api {

void check_memory_budget(const jobs::MemoryEstimate& e, std::size_t budget_bytes,
                         const std::string& field, const std::string& what) {
  if (e.peak_bytes <= budget_bytes) return;
  throw validation(
      field, what + " needs an estimated " + jobs::format_bytes(e.peak_bytes) + " of memory (" +
                 std::to_string(e.peak_bytes) + " bytes, at its " + e.peak_phase +
                 "), over server.job_memory_budget_bytes = " + jobs::format_bytes(budget_bytes) +
                 " (" + std::to_string(budget_bytes) +
                 " bytes); make it shorter or raise the budget");
}

jobs::RunShape run_shape(const SpecDocument& spec, std::size_t reference_samples) {
  jobs::RunShape s;
  s.reference_samples = reference_samples;
  s.kind = spec.controller.config.kind;
  s.variant = spec.controller.config.variant;
  s.iterations = spec.controller.config.classical_iterations;
  if (spec.controller.config.kind == control::ControllerKind::kOpenLoop)
    s.source_samples = spec.controller.drive.samples_v.size();
  if (spec.reference && std::holds_alternative<RecordReference>(*spec.reference)) {
    const auto& r = std::get<RecordReference>(*spec.reference);
    s.source_samples += r.accel_m_s2.size();
    s.conditioned = r.conditioning.mode == ConditioningMode::kAuto;
  }
  return s;
}

namespace {
// signal::resample_record's output length: every step of dt_out within the record's span.
std::size_t resampled(std::size_t n, double dt_in, double dt_out) {
  if (n < 2) return n;
  if (std::abs(dt_in - dt_out) <= 1e-12 * dt_out) return n;
  const double t_end = static_cast<double>(n - 1) * dt_in;
  return static_cast<std::size_t>(std::floor(t_end / dt_out * (1.0 + 1e-12))) + 1;
}
}  // namespace

std::size_t expected_reference_samples(const SpecDocument& spec, double dt_s) {
  if (!spec.reference) {
    return resampled(spec.controller.drive.samples_v.size(), spec.controller.drive.dt_s, dt_s);
  }
  return std::visit(
      [&](const auto& r) -> std::size_t {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, RandomReference>) {
          return static_cast<std::size_t>(std::llround(r.duration_s / dt_s));
        } else if constexpr (std::is_same_v<T, SineSweepReference>) {
          return static_cast<std::size_t>(std::llround(r.duration_s / dt_s)) + 1;
        } else {
          return resampled(r.accel_m_s2.size(), r.dt_s, dt_s);
        }
      },
      *spec.reference);
}

}  // namespace shakelab::api

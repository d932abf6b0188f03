#include "engine/rt/job.hpp"

#include "engine/enum_tables.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace shakelab::rt {

const char* to_string(JobKind k) noexcept { return enum_name(k); }

const char* to_string(JobStatus s) noexcept { return enum_name(s); }

double level_db_to_scale(double level_db) {
  if (!std::isfinite(level_db) || std::abs(level_db) > 60.0) {
    std::ostringstream os;
    os << "level_db = " << level_db << " must be finite and within +/-60 dB";
    throw std::invalid_argument(os.str());
  }
  return std::pow(10.0, level_db / 20.0);
}

const char* to_string(StopMode m) noexcept { return enum_name(m); }

std::size_t cycles_of(double seconds, double dt_s) noexcept {
  const double n = std::ceil(seconds / dt_s - 1e-9);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

double taper_down(std::size_t k, std::size_t n) noexcept {
  if (k >= n) return 0.0;
  return 0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(n)));
}

void StopParams::validate() const {
  gains.validate();
  const struct {
    const char* name;
    double v;
    bool positive;
  } fields[] = {{"centering_velocity_m_s", centering_velocity_m_s, true},
                {"centering_accel_m_s2", centering_accel_m_s2, true},
                {"centering_jerk_m_s3", centering_jerk_m_s3, true},
                {"rest_displacement_m", rest_displacement_m, false},
                {"rest_velocity_m_s", rest_velocity_m_s, false},
                {"rest_hold_s", rest_hold_s, false},
                {"centering_timeout_s", centering_timeout_s, false},
                {"sensor_null_ramp_s", sensor_null_ramp_s, false},
                {"max_stop_s", max_stop_s, true}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.v) || f.v < 0.0 || (f.positive && f.v == 0.0)) {
      std::ostringstream os;
      os << "stop: " << f.name << " = " << f.v << " must be finite and "
         << (f.positive ? "> 0" : ">= 0");
      throw std::invalid_argument(os.str());
    }
  }
}

void Recording::trim() {
  for (auto* v : {&t, &aref, &a, &err, &x, &dp, &ysp, &u, &a_true, &p1, &p2, &load_cell}) {
    if (!v->empty()) v->resize(samples);
    v->shrink_to_fit();
  }
}

std::size_t Job::max_cycles(double dt_s) const {
  const double settle_s = std::max(limits.abort_fade_s, stop.max_stop_s) +
                          stop.centering_timeout_s + 2.0 * stop.sensor_null_ramp_s;
  return setpoints.size() + static_cast<std::size_t>(std::ceil(settle_s / dt_s)) + 2;
}

void Job::prepare(double dt_s, double end_stop_m) {
  auto fail = [](const std::string& msg) { throw std::invalid_argument("job: " + msg); };
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    std::ostringstream os;
    os << "dt_s = " << dt_s << " must be finite and > 0";
    fail(os.str());
  }
  if (id == 0) fail("id 0 is reserved for 'no job'");
  if (!controller) fail("no controller");
  if (setpoints.empty()) fail("no setpoints");
  if (!std::isfinite(level_scale) || level_scale < 0.0) {
    std::ostringstream os;
    os << "level_scale = " << level_scale << " must be finite and >= 0";
    fail(os.str());
  }
  const double duration_s = static_cast<double>(setpoints.size()) * dt_s;
  if (!std::isfinite(fade_in_s) || !std::isfinite(fade_out_s) || fade_in_s < 0.0 ||
      fade_out_s < 0.0 || fade_in_s + fade_out_s > duration_s + 1e-12) {
    std::ostringstream os;
    os << "fade_in_s = " << fade_in_s << " and fade_out_s = " << fade_out_s
       << " must be >= 0 and together fit the job's " << duration_s << " s";
    fail(os.str());
  }
  if (!std::isfinite(piston_area_m2) || piston_area_m2 <= 0.0) {
    std::ostringstream os;
    os << "piston_area_m2 = " << piston_area_m2 << " must be finite and > 0";
    fail(os.str());
  }
  if (!std::isfinite(velocity_crossover_hz) || velocity_crossover_hz <= 0.0 ||
      velocity_crossover_hz * dt_s > 0.01) {
    std::ostringstream os;
    os << "velocity_crossover_hz = " << velocity_crossover_hz
       << " must be > 0 and well below the control rate " << 1.0 / dt_s << " Hz";
    fail(os.str());
  }
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    const auto& s = setpoints[i];
    if (!std::isfinite(s.a_ref_m_s2) || !std::isfinite(s.d_ref_m) || !std::isfinite(s.v_ref_m_s) ||
        !std::isfinite(s.dp_des_n_s) || !std::isfinite(s.u_ff_v)) {
      std::ostringstream os;
      os << "setpoint " << i << " is not finite (a_ref " << s.a_ref_m_s2 << ", d_ref " << s.d_ref_m
         << ", v_ref " << s.v_ref_m_s << ", dp_des " << s.dp_des_n_s << ", u_ff " << s.u_ff_v
         << ")";
      fail(os.str());
    }
  }
  limits.validate(end_stop_m, dt_s);
  this->end_stop_m = end_stop_m;
  stop.validate();
  stop_model.validate();

  const std::size_t n = max_cycles(dt_s);
  Recording& r = recording;
  // An identification has no reference: 16 x 20 s would hold 77 MB of aref, err and dp zeros.
  const bool ident = kind == JobKind::kIdentification;
  for (auto* v : {&r.t, &r.a, &r.x, &r.ysp, &r.u}) v->assign(n, 0.0);
  for (auto* v : {&r.aref, &r.err, &r.dp}) ident ? v->clear() : v->assign(n, 0.0);
  for (auto* v : {&r.p1, &r.p2, &r.load_cell}) ident ? v->assign(n, 0.0) : v->clear();
  // a_true is sized here and cleared by the loop when the plant offers no truth.
  r.a_true.assign(n, 0.0);
  for (auto* v : {&r.t, &r.a, &r.x, &r.ysp, &r.u, &r.aref, &r.err, &r.dp, &r.a_true, &r.p1, &r.p2,
                  &r.load_cell}) {
    v->shrink_to_fit();
  }
  const std::size_t blocks = (setpoints.size() + kEnvelopeBlock - 1) / kEnvelopeBlock;
  d_ref_block_min.assign(blocks, 0.0);
  d_ref_block_max.assign(blocks, 0.0);
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    const std::size_t b = i / kEnvelopeBlock;
    d_ref_block_min[b] = std::min(d_ref_block_min[b], setpoints[i].d_ref_m);
    d_ref_block_max[b] = std::max(d_ref_block_max[b], setpoints[i].d_ref_m);
  }
  d_ref_min_m = *std::min_element(d_ref_block_min.begin(), d_ref_block_min.end());
  d_ref_max_m = *std::max_element(d_ref_block_max.begin(), d_ref_block_max.end());
  // The fade's gains once, so that the cycle looks up what it would compute (a cosine per
  // block of the excursion, ~20 of them for a 0.5 s fade, cost more than the plant's step).
  const std::size_t fade = cycles_of(limits.abort_fade_s, dt_s);
  fade_table.clear();
  if (fade <= kFadeTableMax) {
    fade_table.resize(fade);
    for (std::size_t k = 0; k < fade; ++k) fade_table[k] = taper_down(k, fade);
  }
  fade_table.shrink_to_fit();
  r.samples = 0;
  status = JobStatus::kPending;
  abort = AbortInfo{};
  samples_executed = 0;
  cycles_executed = 0;
}

double Job::faded_envelope(std::size_t n, double dt_s) const noexcept {
  const std::size_t total = setpoints.size();
  if (n >= total) return 0.0;
  double w = level_scale;
  const double t_in = static_cast<double>(n) * dt_s;
  if (fade_in_s > 0.0 && t_in < fade_in_s) {
    w *= 0.5 * (1.0 - std::cos(std::numbers::pi * t_in / fade_in_s));
  }
  // Mirror of the fade-in: the last setpoint sits at t_out = 0.
  const double t_out = static_cast<double>(total - 1 - n) * dt_s;
  if (fade_out_s > 0.0 && t_out < fade_out_s) {
    w *= 0.5 * (1.0 - std::cos(std::numbers::pi * t_out / fade_out_s));
  }
  return w;
}

void Job::reference_excursion(std::size_t n, std::size_t count, double& lo_m,
                              double& hi_m) const noexcept {
  lo_m = hi_m = 0.0;
  if (count == 0 || d_ref_block_min.empty() || n >= setpoints.size()) return;
  const std::size_t last = std::min(n + count - 1, setpoints.size() - 1);
  const double k = std::abs(level_scale);
  for (std::size_t b = n / kEnvelopeBlock; b <= last / kEnvelopeBlock; ++b) {
    // The fade only falls: its value where the block enters the window bounds the block.
    const std::size_t first = std::max(n, b * kEnvelopeBlock);
    const double g = fade_gain(first - n, count);
    lo_m = std::min(lo_m, g * k * d_ref_block_min[b]);
    hi_m = std::max(hi_m, g * k * d_ref_block_max[b]);
  }
}

}  // namespace shakelab::rt

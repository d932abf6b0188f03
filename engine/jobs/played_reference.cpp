#include "engine/jobs/played_reference.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "engine/signal/conditioning.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/stats.hpp"

namespace shakelab::jobs {

namespace {

std::string pct(double v) {
  std::ostringstream os;
  os.precision(3);
  os << 100.0 * v << " %";
  return os.str();
}

}  // namespace

PlayedReference played_reference(std::span<const double> a, double dt_s, double fade_in_s,
                                 double fade_out_s, double rest_tolerance, double band_lo_hz,
                                 double band_hi_hz) {
  if (a.empty() || !(dt_s > 0.0) || !(fade_in_s >= 0.0) || !(fade_out_s >= 0.0) ||
      !(rest_tolerance >= 0.0) || !std::isfinite(fade_in_s + fade_out_s + rest_tolerance)) {
    std::ostringstream os;
    os << "played_reference: need a non-empty reference, dt_s > 0, fades and tolerance >= 0; got "
       << a.size() << " samples, dt " << dt_s << ", fades " << fade_in_s << "/" << fade_out_s
       << ", tolerance " << rest_tolerance;
    throw std::invalid_argument(os.str());
  }
  PlayedReference p;
  const double peak = signal::peak_abs(a);
  p.end_accel_rel = peak > 0.0 ? std::max(std::abs(a.front()), std::abs(a.back())) / peak : 0.0;
  const signal::EndMotion em = signal::end_motion(a, dt_s);
  p.end_velocity_rel = em.velocity_rel;
  p.end_displacement_rel = em.displacement_rel;
  // At rest = not moving: acceleration and velocity at both ends. A final displacement is a
  // position, not motion (the paper's Hann-windowed reference ends 12.5 % of its peak
  // displacement off its start with v and a at 0); it is reported, and the TVC's drift-free
  // displacement reference does not carry it. Fading it out would change the reference over the
  // last fade by up to d_end / fade^2.
  const double worst = std::max(p.end_accel_rel, p.end_velocity_rel);
  const double taper =
      std::min(std::max(fade_in_s, fade_out_s), 0.5 * static_cast<double>(a.size() - 1) * dt_s);
  const std::string ends = "a and v at its ends within " + pct(p.end_accel_rel) + " and " +
                           pct(p.end_velocity_rel) + " of their peaks (tolerance " +
                           pct(rest_tolerance) + "), final displacement " +
                           pct(p.end_displacement_rel) + " of its peak";
  if (worst <= rest_tolerance || !(taper > 0.0)) {
    p.a_m_s2.assign(a.begin(), a.end());
    p.reason = (worst <= rest_tolerance ? "played as given: it starts and ends at rest; "
                                        : "played as given: fades are off; ") +
               ends;
    return p;
  }
  p.as_given = false;
  p.fade_s = taper;
  // The taper of the drift-free motion (signal::rest_to_rest_taper's Motion form: w a + 2 w' v +
  // w'' d, then its exact end correction): faded from where the TVC holds the table.
  std::vector<double> given(a.begin(), a.end());
  auto motion = signal::integrate_band_limited(given, dt_s, band_lo_hz, band_hi_hz);
  p.a_m_s2 = signal::rest_to_rest_taper(
      signal::Motion{std::move(given), std::move(motion.velocity), std::move(motion.displacement)},
      dt_s, taper);
  std::ostringstream os;
  os.precision(3);
  os << "faded rest-to-rest over " << taper << " s at each end (displacement faded, velocity "
     << "and acceleration derived): it does not start and end at rest; " << ends;
  p.reason = os.str();
  return p;
}

void add_given_reference_metrics(RunMetrics& m, const rt::Job& job, const PlayedReference& played,
                                 std::span<const double> a_ref,
                                 std::span<const double> a_unconditioned) {
  const bool conditioned = !a_unconditioned.empty();
  m.reference_as_given = played.as_given && !conditioned;
  m.reference_reason = played.reason;
  m.accel_error_rms_given_m_s2 = m.accel_error_rms_m_s2;
  const auto& r = job.recording;
  const std::size_t n = std::min(job.samples_executed, r.samples);
  const std::size_t len = played.a_m_s2.size();
  if (n == 0 || a_ref.size() != len || (conditioned && a_unconditioned.size() != len)) return;
  const std::span<const double> given = conditioned ? a_unconditioned : a_ref;
  const std::span<const double> p = played.a_m_s2;
  const double g = job.level_scale;
  const bool truth = r.a_true.size() >= n;
  // The recorded aref is level * played; a reference x at the same level is
  // aref + level * (x - played), sample by sample. Past the reference (an open-loop drive
  // longer than it) both are 0.
  auto rms_against = [&](std::span<const double> x, bool true_accel) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e =
          (true_accel ? r.aref[i] - r.a_true[i] : r.err[i]) + (i < len ? g * (x[i] - p[i]) : 0.0);
      s += e * e;
    }
    return std::sqrt(s / static_cast<double>(n));
  };
  m.accel_error_rms_given_m_s2 = rms_against(given, false);
  if (truth) m.accel_error_rms_given_true_m_s2 = rms_against(given, true);
  if (conditioned) m.accel_error_rms_conditioned_m_s2 = rms_against(a_ref, false);
  double sd = 0.0, sc = 0.0, sg = 0.0;
  for (std::size_t i = 0; i < len; ++i) {
    sd += (given[i] - p[i]) * (given[i] - p[i]);
    sc += (given[i] - a_ref[i]) * (given[i] - a_ref[i]);
    sg += given[i] * given[i];
  }
  m.reference_difference_rms_m_s2 = g * std::sqrt(sd / static_cast<double>(len));
  if (conditioned) {
    m.reference_reason =
        "conditioned as the spec asks (reference_summary.conditioning; it "
        "changed the record by " +
        pct(sg > 0.0 ? std::sqrt(sc / sg) : 0.0) +
        " of its rms), then the conditioned record was " + played.reason;
  }
}

}  // namespace shakelab::jobs

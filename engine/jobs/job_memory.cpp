#include "engine/jobs/job_memory.hpp"

#include <cmath>
#include <cstdio>

#include "engine/control/setpoint.hpp"
#include "engine/signal/fft.hpp"
#include "engine/sysid/excitation.hpp"

namespace shakelab::jobs {
namespace {

constexpr std::size_t kD = sizeof(double);
constexpr std::size_t kC = 2 * sizeof(double);  // std::complex<double>
constexpr std::size_t kSetpoint = sizeof(control::Setpoint);
/// Signals a prepared job records per cycle (rt::Job::prepare: 9 for either kind, the
/// simulator's true acceleration included).
constexpr std::size_t kRecorded = 9;
/// Signals archived per run and columns of an identification record.
constexpr std::size_t kArchived = 7;

std::size_t bins(std::size_t n) { return n / 2 + 1; }
/// signal::RealFft(n): an n-double real buffer and n/2+1 complex bins (fftw_malloc).
std::size_t fft(std::size_t n) { return n * kD + bins(n) * kC; }

/// signal::integrate_band_limited over n samples: its FFT of next_fast_size(2n), a real buffer
/// and three spectra, while the velocity and displacement (2n doubles, the result) are filled.
std::size_t integrate(std::size_t n) {
  const std::size_t np = signal::next_fast_size(2 * n);
  return fft(np) + np * kD + 3 * bins(np) * kC + 2 * n * kD;
}

/// control::SpectralFilter over n samples and its output: FFT, response (interpolated into a
/// temporary first), spectrum, work buffer, the n-sample result.
std::size_t spectral_filter(std::size_t n, control::Variant v) {
  const std::size_t nf = v == control::Variant::kPaper ? n : signal::next_fast_size(2 * n);
  return fft(nf) + 3 * bins(nf) * kC + nf * kD + n * kD;
}

/// jobs::run_metrics over n recorded samples: the whole record's velocity (kept for the stop's
/// figures) while a copy of a is integrated again for the tracking phase's peak velocity,
/// then the band FFT of next_fast_size(n) with its input and spectrum.
std::size_t metrics(std::size_t n) {
  const std::size_t nf = signal::next_fast_size(n);
  return 2 * n * kD + std::max(integrate(n), nf * kD + fft(nf) + bins(nf) * kC);
}

/// signal::band_limited_random over n samples: FFT, spectrum, the returned samples.
std::size_t band_random(std::size_t n) { return fft(n) + bins(n) * kC + n * kD; }

struct Peak {
  MemoryEstimate e;
  void at(const char* phase, std::size_t bytes) {
    if (bytes > e.peak_bytes) {
      e.peak_bytes = bytes;
      e.peak_phase = phase;
    }
  }
};

}  // namespace

std::size_t settle_cycles(const rt::InterlockLimits& limits, const rt::StopParams& stop,
                          double dt_s) {
  rt::Job j;
  j.limits = limits;
  j.stop = stop;
  return j.max_cycles(dt_s);  // no setpoints: what the loop may run past them
}

std::size_t prepared_job_bytes(const rt::Job& job) {
  const auto& r = job.recording;
  std::size_t b = job.setpoints.capacity() * kSetpoint;
  for (const auto* v : {&r.t, &r.aref, &r.a, &r.err, &r.x, &r.dp, &r.ysp, &r.u, &r.a_true, &r.p1,
                        &r.p2, &r.load_cell})
    b += v->capacity() * kD;
  return b;
}

MemoryEstimate identification_memory(const sysid::IdentificationSettings& s, double dt_s,
                                     std::size_t settle) {
  const std::size_t nb = sysid::block_samples(s, dt_s);
  // The rest record of the noise floor (issue 19) is played and recorded ahead of the blocks.
  const std::size_t N =
      nb * static_cast<std::size_t>(std::max(s.blocks, 0)) + sysid::rest_samples(s, dt_s);
  const std::size_t n = N + settle;
  Peak p;
  p.e.job_bytes = N * kSetpoint + kRecorded * n * kD;
  // build_identification_job: the excitation (built block by block, two blocks at a time on
  // two cores) and a zero reference are alive while the setpoints are made and the job is
  // prepared.
  p.at("excitation", N * kD + 2 * (band_random(nb) + nb * kD));
  p.at("preparation", 2 * N * kD + p.e.job_bytes);
  p.at("loop", p.e.job_bytes);
  // identification_record copies seven columns while the finished job is still held.
  p.at("recording handover", p.e.job_bytes + kArchived * N * kD);
  // identify_from_record, block by block on two lanes (two blocks at a time): per lane nine
  // working columns, an FFT and three spectra for the least squares; two spectral
  // accumulators, and per lane the force, an FFT and three spectra.
  const std::size_t ls = 2 * (9 * nb * kD + fft(nb) + 3 * bins(nb) * kC);
  const std::size_t spectra = 2 * (2 * bins(nb) * kC + 3 * bins(nb) * kD) +
                              2 * (nb * kD + fft(nb) + 3 * bins(nb) * kC) + band_random(nb) +
                              fft(nb) + 10 * bins(nb) * kC;
  p.at("post-processing", kArchived * N * kD + std::max(ls, spectra));
  return p.e;
}

MemoryEstimate run_memory(const RunShape& r, double dt_s, std::size_t settle) {
  (void)dt_s;
  const std::size_t M = r.reference_samples;
  const std::size_t n = M + settle;
  const std::size_t job = M * kSetpoint + kRecorded * n * kD;
  // The orchestrator holds the spec (with a record's or a drive's own samples) and the
  // reference twice (as built and as handed to the job builder) while the run lasts.
  // A conditioned record's unconditioned copy at dt_s is held for the as-given figures.
  const std::size_t base = r.source_samples * kD + (r.conditioned ? 3 : 2) * M * kD;
  Peak p;
  p.e.job_bytes = job;
  // Loading the spec: the archived document (about 24 bytes a sample) and its JSON DOM.
  p.at("loading the spec", r.source_samples * (24 + 48 + kD));
  p.at("reference", base + std::max(band_random(M), integrate(M)));
  using control::ControllerKind;
  switch (r.kind) {
    case ControllerKind::kFlTvc:
    case ControllerKind::kFl:
      p.at("drift-free integration", base + integrate(M));
      p.at("drive", base + 2 * M * kD + spectral_filter(M, r.variant));
      p.at("preparation", base + 3 * M * kD + job);
      break;
    case ControllerKind::kClassical:
      p.at("drive", base + spectral_filter(M, r.variant));
      p.at("preparation", base + M * kD + job);
      break;
    case ControllerKind::kOpenLoop:
      p.at("drive", base + M * kD + spectral_filter(r.source_samples, control::Variant::kPaper));
      p.at("preparation", base + 2 * M * kD + job);
      break;
  }
  p.at("loop", base + job);
  p.at("run metrics", base + job + metrics(n));
  if (r.kind == ControllerKind::kClassical && r.iterations > 1) {
    // Between passes: the finished pass, the next drive (error, filter, correction) and then
    // the next job, prepared while the finished one is still held.
    p.at("classical update", base + job + 3 * M * kD + spectral_filter(M, r.variant) + M * kD);
    p.at("classical next pass", base + 2 * job + M * kD);
  }
  // Archiving: each signal is shrunk to its length (a copy), encoded and bound to SQLite.
  p.at("archive", base + job + 3 * n * kD);
  return p.e;
}

MemoryEstimate reference_memory(std::size_t M, std::size_t source, bool random) {
  Peak p;
  // The spec holds the record as given; a record is scaled (a copy) and resampled with an FFT
  // of the input and one of the output length.
  const std::size_t spec = source * kD;
  p.at("building the reference", random ? spec + band_random(M) + M * kD
                                        : spec + 2 * source * kD + fft(source) + fft(M) +
                                              bins(source) * kC + bins(M) * kC + 2 * M * kD);
  // summarize(): the played reference, a copy with the level applied, and its integration.
  p.at("reference summary", spec + 2 * M * kD + integrate(M));
  return p.e;
}

std::string format_bytes(std::size_t b) {
  char buf[32];
  const double v = static_cast<double>(b);
  if (b >= (std::size_t{1} << 30)) {
    std::snprintf(buf, sizeof buf, "%.2f GiB", v / 1073741824.0);
  } else if (b >= (std::size_t{1} << 20)) {
    std::snprintf(buf, sizeof buf, "%.0f MiB", v / 1048576.0);
  } else if (b >= 1024) {
    std::snprintf(buf, sizeof buf, "%.0f KiB", v / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%zu B", b);
  }
  return buf;
}

}  // namespace shakelab::jobs

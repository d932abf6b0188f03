// The memory a job states before it is accepted (jobs::identification_memory, run_memory)
// against what the job really takes: the prepared rt::Job to the byte, and the peak against
// the high-water mark (VmHWM) of a child process that runs the job's whole pipeline, as the
// server does, measured from its resident size before it starts.
#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/job_memory.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/reference.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::jobs {
namespace {

plant::PlantParams params() { return plant::PlantParams{}; }

sysid::IdentificationSettings ident_settings(int blocks, double block_s) {
  sysid::IdentificationSettings s;
  s.blocks = blocks;
  s.block_duration_s = block_s;
  return s;
}

rt::InterlockLimits limits() {
  rt::InterlockLimits l;
  l.stroke_limit_m = 0.14;
  l.velocity_limit_m_s = 1.2;
  l.rms_abort_m_s2 = 0.0;
  return l;
}

std::size_t status_kib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stoul(line.substr(std::string(key).size()));
  return 0;
}

/// Runs f in a child process; returns its VmHWM minus its VmRSS just before f, in bytes.
/// The child inherits the parent's heap, resident free chunks included (what the parent freed
/// after, e.g., its identification), and glibc's mmap threshold as the parent's frees raised
/// it: f's buffers then land in memory already counted in VmRSS and the peak is understated by
/// however much the allocation order lets them reuse (42.9 MB for the 20 s run, against 59.0
/// MB with every buffer fresh). So the child returns what it can (malloc_trim) and serves
/// every buffer of 128 KiB or more by its own mapping (a fixed M_MMAP_THRESHOLD, which also
/// stops glibc from raising it): the figure is what f itself makes resident.
template <class F>
std::size_t peak_of(F f) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::mallopt(M_MMAP_THRESHOLD, 128 * 1024);
    ::malloc_trim(0);
    const std::size_t before = status_kib("VmRSS:");
    f();
    const std::size_t delta = (status_kib("VmHWM:") - before) * 1024;
    (void)!::write(fds[1], &delta, sizeof delta);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::size_t delta = 0;
  EXPECT_EQ(::read(fds[0], &delta, sizeof delta), static_cast<ssize_t>(sizeof delta));
  ::close(fds[0]);
  int st = 0;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  return delta;
}

std::size_t settle() { return settle_cycles(limits(), rt::StopParams{}, params().dt_s); }

std::unique_ptr<rt::Job> run_on_plant(std::unique_ptr<rt::Job> job) {
  io::SimulatedPlant plant(params());
  job->on_start = [](io::Plant& p) { p.reset(); };
  rt::LoopConfig lc;
  lc.pacing = rt::Pacing::kFast;
  (void)rt::run_blocking(plant, *job, lc);
  return job;
}

sysid::IdentificationResult small_identification() {
  const auto s = ident_settings(2, 4.0);
  auto job = run_on_plant(build_identification_job(s, KnownPlant::from(params()), limits(), 1));
  const auto rec = identification_record(*job, s);
  return sysid::identify_from_record(rec, s, params());
}

TEST(JobMemory, PreparedIdentificationJobToTheByte) {
  const auto s = ident_settings(3, 2.5);
  const auto job = build_identification_job(s, KnownPlant::from(params()), limits(), 1);
  const auto est = identification_memory(s, params().dt_s, settle());
  EXPECT_EQ(prepared_job_bytes(*job), est.job_bytes);
}

TEST(JobMemory, PreparedRunJobToTheByte) {
  const auto ident = small_identification();
  RunInputs in;
  in.a_ref_m_s2 = signal::random_reference(1.0, 40.0, 3.0, params().dt_s, 1, {}, 5.0);
  in.band_lo_hz = 0.5;
  in.band_hi_hz = 50.0;
  in.fade_in_s = in.fade_out_s = 0.25;
  in.limits = limits();
  for (auto kind : {control::ControllerKind::kFlTvc, control::ControllerKind::kClassical}) {
    in.controller.kind = kind;
    const auto job = build_run_job(in, KnownPlant::from(params()), &ident, 2);
    RunShape shape;
    shape.reference_samples = in.a_ref_m_s2.size();
    shape.kind = kind;
    EXPECT_EQ(prepared_job_bytes(*job), run_memory(shape, params().dt_s, settle()).job_bytes);
  }
}

// The stated peak must cover the measured one and not overstate it by much: 0.95 .. 1.25 of
// the measured high-water mark (FFTW rounds its buffers, small allocations still reuse the
// heap; and the recording reserves room for the longest planned stop, which the budget must
// count but a run that is not stopped never makes resident: 1.11 for the 20 s run). The bound
// was 1.5, then 1.6, while peak_of let the child reuse the parent's resident heap.
void expect_close(std::size_t stated, std::size_t measured, const char* what) {
  std::printf("%s: stated %zu B, measured %zu B (ratio %.3f)\n", what, stated, measured,
              static_cast<double>(stated) / static_cast<double>(measured));
  EXPECT_GE(static_cast<double>(stated), 0.95 * static_cast<double>(measured)) << what;
  EXPECT_LE(static_cast<double>(stated), 1.25 * static_cast<double>(measured)) << what;
}

TEST(JobMemory, IdentificationPeakMatchesTheProcess) {
  const auto s = ident_settings(3, 8.0);
  const auto est = identification_memory(s, params().dt_s, settle());
  const std::size_t measured = peak_of([&] {
    auto job = run_on_plant(build_identification_job(s, KnownPlant::from(params()), limits(), 1));
    const auto rec = identification_record(*job, s);
    job.reset();
    (void)sysid::identify_from_record(rec, s, params());
  });
  EXPECT_EQ(est.peak_phase, "recording handover");
  expect_close(est.peak_bytes, measured, "identification 3 x 8 s");
}

TEST(JobMemory, RunPeakMatchesTheProcess) {
  const auto ident = small_identification();
  const double dt = params().dt_s;
  // As the orchestrator does: the reference as built, a copy in the inputs, the job, its
  // metrics twice, its recording trimmed for the archive.
  const auto ref = signal::random_reference(1.0, 40.0, 20.0, dt, 1, {}, 3.0);
  RunShape shape;
  shape.reference_samples = ref.size();
  const auto est = run_memory(shape, dt, settle());
  const std::size_t measured = peak_of([&] {
    RunInputs in;
    in.a_ref_m_s2 = ref;
    in.band_lo_hz = 0.5;
    in.band_hi_hz = 50.0;
    in.fade_in_s = in.fade_out_s = 0.25;
    in.limits = limits();
    in.limits.rms_abort_m_s2 = 0.0;
    auto job = run_on_plant(build_run_job(in, KnownPlant::from(params()), &ident, 2));
    (void)run_metrics(*job, dt);
    (void)run_metrics(*job, dt);
    job->recording.trim();
  });
  expect_close(est.peak_bytes, measured, "fl_tvc run 20 s");
}

TEST(JobMemory, LargestDefaultsAndMessages) {
  const double dt = params().dt_s;
  // The paper's 16 x 20 s identification fits 1 GiB; the 64 x 120 s the parser allows did not.
  EXPECT_LT(identification_memory(ident_settings(16, 20.0), dt, settle()).peak_bytes,
            std::size_t{1} << 30);
  EXPECT_GT(identification_memory(ident_settings(64, 120.0), dt, settle()).peak_bytes,
            std::size_t{8} << 30);
  EXPECT_EQ(format_bytes(std::size_t{3} << 29), "1.50 GiB");
  EXPECT_EQ(format_bytes(5u << 20), "5 MiB");
}

}  // namespace
}  // namespace shakelab::jobs

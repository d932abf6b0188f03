#pragma once
// Test support for the I/O link: the UdpPlant configuration that reaches an I/O-unit
// emulator on a loopback port (faulty_unit.hpp serves one), and the two jobs the lockstep
// comparison runs (an open-loop drive, an FL+TVC run on an in-process identification).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "engine/io/io_unit.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/io/udp_plant.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/reference.hpp"
#include "engine/sysid/identification.hpp"
#include "faulty_unit.hpp"

namespace shakelab::io::testing {

inline IoUnitConfig unit_config(NoiseSettings noise = {}) {
  IoUnitConfig c;
  c.channels = ChannelMap::from_sensors(c.plant.sensors);
  c.noise = noise;
  return c;
}

inline UdpPlantConfig plant_config(std::uint16_t port, proto::SessionMode mode) {
  UdpPlantConfig c;
  c.unit = "127.0.0.1:" + std::to_string(port);
  c.local = "127.0.0.1:0";
  c.channels = ChannelMap::from_sensors(plant::SensorParams{});
  c.mode = mode;
  return c;
}

/// Every job of a comparison starts as the server starts one: from rest, noise seeded.
inline void prepare_start(rt::Job& job, NoiseSettings noise) {
  job.on_start = [noise](Plant& p) {
    p.reset();
    if (auto* s = dynamic_cast<SimulatedPlant*>(&p)) s->set_noise(noise);
  };
}

/// Open loop: a two-tone voltage drive with fades, 2 s.
inline std::unique_ptr<rt::Job> open_loop_job(double duration_s = 2.0) {
  const plant::PlantParams pp;
  jobs::RunInputs in;
  in.controller.kind = control::ControllerKind::kOpenLoop;
  const auto n = static_cast<std::size_t>(std::llround(duration_s / pp.dt_s));
  in.drive_v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * pp.dt_s;
    in.drive_v[i] = 0.4 * std::sin(2 * M_PI * 3.0 * t) + 0.2 * std::sin(2 * M_PI * 17.0 * t);
  }
  in.fade_in_s = in.fade_out_s = 0.1;
  in.limits.frozen_cycles = 0;
  return jobs::build_run_job(in, jobs::KnownPlant::from(pp), nullptr, 1);
}

/// A small noise-free identification of the in-process simulator (4 x 5 s).
inline const sysid::IdentificationResult& small_identification() {
  static const sysid::IdentificationResult result = [] {
    const plant::PlantParams pp;
    SimulatedPlant sim(pp);
    sysid::IdentificationSettings s;
    s.blocks = 4;
    s.block_duration_s = 5.0;
    return sysid::identify(sim, s, pp);
  }();
  return result;
}

/// FL + TVC (improved variant) tracking a 1-40 Hz random reference of 10 m/s^2 peak.
inline std::unique_ptr<rt::Job> fl_tvc_job(double duration_s = 2.0) {
  const plant::PlantParams pp;
  jobs::RunInputs in;
  in.a_ref_m_s2 = signal::random_reference(1.0, 40.0, duration_s, pp.dt_s, 3, {}, 10.0);
  in.band_lo_hz = 1.0;
  in.band_hi_hz = 40.0;
  in.controller.kind = control::ControllerKind::kFlTvc;
  in.controller.variant = control::Variant::kImproved;
  in.fade_in_s = in.fade_out_s = 0.25;
  in.limits.frozen_cycles = 0;
  return jobs::build_run_job(in, jobs::KnownPlant::from(pp), &small_identification(), 2);
}

struct Diff {
  double max_rel = 0.0;   // max |a - b| / max |a| over the signal
  std::size_t equal = 0;  // samples equal bit for bit
  std::size_t samples = 0;
};

inline Diff compare(const std::vector<double>& a, const std::vector<double>& b) {
  Diff d;
  d.samples = std::min(a.size(), b.size());
  double peak = 0.0, err = 0.0;
  for (std::size_t i = 0; i < d.samples; ++i) {
    peak = std::max(peak, std::abs(a[i]));
    err = std::max(err, std::abs(a[i] - b[i]));
    d.equal += a[i] == b[i];
  }
  d.max_rel = peak > 0 ? err / peak : err;
  return d;
}

inline void print_diff(const char* name, const char* sig, const Diff& d) {
  std::printf("[lockstep] %-8s %-4s max |diff|/peak = %.3g, bit-identical %zu of %zu\n", name, sig,
              d.max_rel, d.equal, d.samples);
}

inline rt::LoopConfig fast_loop() {
  rt::LoopConfig c;
  c.pacing = rt::Pacing::kFast;
  c.lock_memory = false;
  c.sched_priority = 0;
  return c;
}

}  // namespace shakelab::io::testing

// One orchestration path: the same plan executed by the service's way (submitted to a running
// rt::Loop, jobs::LoopExecutor) and by the reproduction's way (rt::run_blocking in this thread,
// jobs::BlockingExecutor) gives bit-identical passes, for an identification and for the
// classical method's iterations; and the iterations do what Section 4.2 says they do.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/plan.hpp"
#include "engine/jobs/plant_setup.hpp"
#include "engine/jobs/reference.hpp"

namespace shakelab::jobs {
namespace {

rt::LoopConfig fast() {
  rt::LoopConfig c;
  c.pacing = rt::Pacing::kFast;
  c.sched_priority = 0;
  c.lock_memory = false;
  return c;
}

// Both ways run on a fresh simulator of the same parameters, noise on (its seed per job).
struct TwoWays {
  plant::PlantParams params;
  io::SimulatedPlant blocking_plant{params};
  io::SimulatedPlant loop_plant{params};
  rt::Loop loop{loop_plant, fast()};
  BlockingExecutor blocking{blocking_plant, fast()};
  LoopExecutor on_loop{loop};
  TwoWays() { loop.start(); }
  ~TwoWays() { loop.stop(); }
  static PassHooks hooks(io::SimulatedPlant& p, std::vector<std::vector<double>>* drives) {
    PassHooks h;
    h.prepare = [&p](rt::Job& job, int, int) { job.on_start = start_from_rest(&p, {true, 5}); };
    if (drives) {
      h.finished = [drives](const rt::Job& job, int) {
        std::vector<double> d;
        for (const auto& s : job.setpoints) d.push_back(s.u_ff_v);
        drives->push_back(std::move(d));
      };
    }
    return h;
  }
};

sysid::IdentificationSettings short_identification() {
  sysid::IdentificationSettings s;
  s.blocks = 2;
  s.block_duration_s = 5.0;
  s.band_lo_hz = 1.0;
  s.seed = 3;
  return s;
}

sysid::IdentificationResult identified(TwoWays& w) {
  const IdentificationPlan plan{short_identification(), rt::InterlockLimits{}, {}, 1};
  return execute_identification(plan, w.params, w.blocking,
                                TwoWays::hooks(w.blocking_plant, nullptr));
}

// A classical run of a 2-30 Hz random reference of `duration_s` and peak `peak_m_s2`.
RunInputs classical_inputs(const TwoWays& w, double duration_s, double peak_m_s2, int passes) {
  signal::RandomReferenceSpec r;
  r.band_lo_hz = 2.0;
  r.band_hi_hz = 30.0;
  r.duration_s = duration_s;
  r.target = peak_m_s2;
  const auto ref = build_reference(r, w.params.dt_s);
  RunInputs in;
  in.a_ref_m_s2 = ref.a_m_s2;
  in.band_lo_hz = ref.band.lo_hz;
  in.band_hi_hz = ref.band.hi_hz;
  in.controller.kind = control::ControllerKind::kClassical;
  in.controller.classical_iterations = passes;
  return in;
}

TEST(Plan, IdentificationGivesTheSameResultOnTheLoopAndBlocking) {
  TwoWays w;
  const IdentificationPlan plan{short_identification(), rt::InterlockLimits{}, {}, 1};
  const auto a =
      execute_identification(plan, w.params, w.blocking, TwoWays::hooks(w.blocking_plant, nullptr));
  const auto b =
      execute_identification(plan, w.params, w.on_loop, TwoWays::hooks(w.loop_plant, nullptr));
  EXPECT_EQ(a.hydraulics.area_m2, b.hydraulics.area_m2);
  EXPECT_EQ(a.hydraulics.bulk_modulus_pa, b.hydraulics.bulk_modulus_pa);
  EXPECT_EQ(a.hydraulics.spool_time_constant_s, b.hydraulics.spool_time_constant_s);
  ASSERT_EQ(a.voltage_response.inv.size(), b.voltage_response.inv.size());
  EXPECT_EQ(a.voltage_response.inv, b.voltage_response.inv);
  EXPECT_EQ(a.response.inv, b.response.inv);
  // Not trivially equal: a real identification (Aw is identified within 1 %).
  EXPECT_NEAR(a.hydraulics.area_m2, w.params.hydraulic.area_m2, 0.01 * w.params.hydraulic.area_m2);
}

TEST(Plan, ClassicalIterationsAreIdenticalOnTheLoopAndBlockingAndContract) {
  TwoWays w;
  const auto ident = identified(w);
  RunInputs in = classical_inputs(w, 1.5, 4.0, 4);
  in.controller.variant = control::Variant::kImproved;
  in.controller.classical_gain = 0.5;
  in.level_scale = 0.5;  // -6 dB: the iteration works on the unit-level drive
  in.fade_in_s = in.fade_out_s = 0.1;
  const auto plan = plan_run(in, 7);
  ASSERT_EQ(plan.passes, 4);
  const auto known = KnownPlant::from(w.params);

  std::vector<std::vector<double>> drives_a, drives_b;
  const auto a =
      execute_run(plan, known, &ident, w.blocking, TwoWays::hooks(w.blocking_plant, &drives_a));
  const auto b =
      execute_run(plan, known, &ident, w.on_loop, TwoWays::hooks(w.loop_plant, &drives_b));
  ASSERT_EQ(a.passes.size(), 4u);
  ASSERT_EQ(b.passes.size(), 4u);
  for (std::size_t k = 0; k < a.passes.size(); ++k) {
    EXPECT_EQ(a.passes[k].status, rt::JobStatus::kCompleted);
    EXPECT_EQ(b.passes[k].status, rt::JobStatus::kCompleted);
    EXPECT_EQ(a.passes[k].metrics.accel_error_rms_m_s2, b.passes[k].metrics.accel_error_rms_m_s2);
    EXPECT_EQ(drives_a[k], drives_b[k]) << "pass " << k;
  }
  EXPECT_EQ(a.last->recording.a, b.last->recording.a);
  EXPECT_EQ(a.last->recording.u, b.last->recording.u);
  // The method itself (Section 4.2): the error falls from the first pass to the last, and each
  // pass plays a different drive.
  EXPECT_LT(a.passes.back().metrics.accel_error_rms_m_s2,
            0.7 * a.passes.front().metrics.accel_error_rms_m_s2);
  EXPECT_NE(drives_a[0], drives_a[1]);
}

TEST(Plan, AStopRequestEndsTheIterationsAfterThePassRunning) {
  TwoWays w;
  const auto ident = identified(w);
  const RunInputs in = classical_inputs(w, 0.5, 2.0, 5);
  auto hooks = TwoWays::hooks(w.blocking_plant, nullptr);
  int asked = 0;
  hooks.stop_requested = [&] { return ++asked >= 2; };
  const auto out =
      execute_run(plan_run(in, 1), KnownPlant::from(w.params), &ident, w.blocking, hooks);
  EXPECT_EQ(out.passes.size(), 2u);
}

}  // namespace
}  // namespace shakelab::jobs

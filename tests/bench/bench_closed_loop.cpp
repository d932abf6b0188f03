// One 20 s closed-loop run (FL + TVC, paper and improved variants) on the simulated plant: wall
// time of the whole run (plant + controller, 200,000 cycles), and of the controller's update alone.
// Goal (issue 4): a 20 s run under 30 ms. The drive comes from the analytical IF and the FL
// uses the true hydraulic parameters: identification is not what is measured here.
#include <benchmark/benchmark.h>

#include <complex>
#include <string>
#include <vector>

#include "engine/control/complementary_filter.hpp"
#include "engine/control/drive.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "../engine/control/true_fl_params.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/plant/linear_model.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"

namespace {
using namespace shakelab;

struct Setup {
  plant::PlantParams pp;
  std::vector<control::Setpoint> sp;
  control::FlParams fl;
  Setup() {
    signal::RandomReferenceSpec rs;
    const auto a = signal::random_reference(rs);
    const auto mot = signal::integrate_band_limited(a, pp.dt_s, 0.5, 100.0);
    sysid::FrequencyResponse r;
    for (int k = 1; k <= 2000; ++k) r.freq_hz.push_back(0.05 * k);
    r.frf = plant::force_rate_frf(pp, r.freq_hz);
    for (auto h : r.frf) r.inv.push_back(1.0 / h);
    const auto dp = control::fl_drive(a, pp.dt_s, r, control::DriveConvolution::kCircular);
    sp = control::make_fl_setpoints(a, mot.velocity, mot.displacement, dp);
    fl = control::testing::true_fl(pp);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

void BM_ClosedLoop20s(benchmark::State& state) {
  const Setup& s = setup();
  io::SimulatedPlant plant(s.pp, {state.range(0) != 0, 7});
  control::FlTvcOptions o;
  o.variant = state.range(1) ? control::Variant::kImproved : control::Variant::kPaper;
  control::FlTvcController c(s.fl, o);
  control::ComplementaryVelocityFilter velocity(s.pp.dt_s, 2.0);
  for (auto _ : state) {
    plant.reset();
    c.reset();
    velocity.reset();
    for (const auto& sp : s.sp) {
      const io::Measurements m = plant.read();
      plant.write(c.update(m, velocity.update(m.x_m, m.a_m_s2), sp));
      plant.advance();
    }
    benchmark::DoNotOptimize(plant.read().a_m_s2);
  }
  state.counters["cycles"] = static_cast<double>(s.sp.size());
  state.SetLabel(std::string(state.range(0) ? "noise on" : "noise off") +
                 (state.range(1) ? ", improved" : ", paper"));
}
BENCHMARK(BM_ClosedLoop20s)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"noise", "improved"})
    ->Unit(benchmark::kMillisecond);

void BM_ControllerUpdate(benchmark::State& state) {
  const Setup& s = setup();
  control::FlTvcController c(s.fl, control::FlTvcOptions{});
  io::Measurements m;
  m.p1_pa = 15e6;
  m.p2_pa = 13e6;
  std::size_t i = 0;
  for (auto _ : state) {
    m.x_m = 1e-3 * static_cast<double>(i % 7);
    benchmark::DoNotOptimize(c.update(m, 0.01, s.sp[i]));
    i = (i + 1) % s.sp.size();
  }
}
BENCHMARK(BM_ControllerUpdate)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();

#pragma once
// The 20 s FL+TVC closed-loop run the benchmarks time and count: the paper's random reference,
// its drive from the analytical IF (identification is not what is measured here) and FL
// parameters from the simulator's true hydraulics.
#include <vector>

#include "../engine/control/true_fl_params.hpp"
#include "engine/control/drive.hpp"
#include "engine/control/fl_tvc_controller.hpp"
#include "engine/plant/linear_model.hpp"
#include "engine/signal/integration.hpp"
#include "engine/signal/reference.hpp"

namespace shakelab::bench {

struct ClosedLoopSetup {
  plant::PlantParams pp;
  std::vector<control::Setpoint> sp;  ///< 200,000 setpoints at dt = 1e-4 s
  control::FlParams fl;

  ClosedLoopSetup() {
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

  [[nodiscard]] control::FlTvcOptions options(bool improved) const {
    control::FlTvcOptions o;
    o.variant = improved ? control::Variant::kImproved : control::Variant::kPaper;
    return o;
  }
};

/// Built once per process (the drive takes FFTs of the whole record).
inline const ClosedLoopSetup& closed_loop_setup() {
  static const ClosedLoopSetup s;
  return s;
}

}  // namespace shakelab::bench

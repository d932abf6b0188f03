// The feasibility prediction's tracking error against simulated runs: a noisy Hv
// identification of the Table 1 plant, El Centro 1940 NS conditioned to full scale, then an
// FL+TVC run with sensor noise through the service's job path (jobs::build_run_job +
// rt::run_blocking). The predicted rms of a_ref - a_true (IF random error through S = 1/(1+L),
// accelerometer noise through T = L/(1+L)) is compared with the simulator's true error.
// About 5 s of CPU.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "api/at2.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/jobs/job_builder.hpp"
#include "engine/jobs/prediction.hpp"
#include "engine/rt/job_runner.hpp"
#include "engine/rt/loop.hpp"
#include "engine/signal/conditioning.hpp"
#include "engine/signal/reference.hpp"
#include "engine/signal/stats.hpp"
#include "engine/sysid/identification.hpp"

namespace shakelab::jobs {
namespace {

struct Fixture {
  plant::PlantParams pp;
  io::SimulatedPlant plant{pp};
  KnownPlant known = KnownPlant::from(pp);
  rt::InterlockLimits lim;
  sysid::IdentificationResult ident;
  std::vector<double> a;  // the conditioned record at the control period
  double corner_hz = 0.0;

  Fixture() {
    sysid::IdentificationSettings ids;
    ids.estimator = sysid::Estimator::kHv;
    ids.blocks = 8;
    ids.block_duration_s = 10.0;
    auto job = build_identification_job(ids, known, lim, 1);
    plant.set_noise({true, 1});
    plant.reset();
    rt::LoopConfig cfg;
    cfg.pacing = rt::Pacing::kFast;
    cfg.lock_memory = false;
    rt::run_blocking(plant, *job, cfg);
    ident = sysid::identify_from_record(identification_record(*job, ids), ids, pp);

    std::ifstream f("tests/data/elcentro-1940-ns.at2");
    std::stringstream text;
    text << f.rdbuf();
    const auto rec = api::parse_at2(text.str());
    signal::ConditioningOptions co;
    corner_hz =
        signal::choose_highpass(rec.accel_m_s2, rec.dt_s, co, signal::TableEnvelope{}).corner_hz;
    co.highpass_hz = corner_hz;
    a = signal::resample_record(signal::condition_record(rec.accel_m_s2, rec.dt_s, co), rec.dt_s,
                                known.dt_s);
    a = signal::rest_to_rest_taper(a, known.dt_s, co.taper_s);
  }

  // rms(a_ref - a_true) / rms(a_ref) of a noisy run at these gains.
  double true_error_rel(const control::TvcGains& gains) {
    RunInputs in;
    in.a_ref_m_s2 = a;
    in.band_lo_hz = 0.5 * corner_hz;
    in.band_hi_hz = 0.45 / 0.02;
    in.rest_to_rest = true;
    in.low_frequency_model = true;
    in.controller.kind = control::ControllerKind::kFlTvc;
    in.controller.variant = control::Variant::kImproved;
    in.controller.tvc = gains;
    in.limits = lim;
    auto job = build_run_job(in, known, &ident, 1);
    plant.set_noise({true, 2});
    plant.reset();
    rt::LoopConfig cfg;
    cfg.pacing = rt::Pacing::kFast;
    cfg.lock_memory = false;
    EXPECT_EQ(rt::run_blocking(plant, *job, cfg), rt::JobStatus::kCompleted);
    const auto& r = job->recording;
    const std::size_t n = std::min(job->samples_executed, r.a_true.size());
    double e2 = 0.0, r2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      e2 += (r.aref[i] - r.a_true[i]) * (r.aref[i] - r.a_true[i]);
      r2 += r.aref[i] * r.aref[i];
    }
    return std::sqrt(e2 / r2);
  }

  double predicted_rel(const control::TvcGains& gains) {
    PredictionLimits pl;
    pl.interlocks = lim;
    pl.accel_noise_rms_m_s2 = pp.sensors.noise_rms_v * pp.sensors.accel_gain_m_s2_v;
    return predict_run(a, ident, known, pl, gains).tracking_error_rel;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// Predicted over true error within `tolerance` (relative) at these gains.
void expect_prediction(const control::TvcGains& gains, double tolerance) {
  const double truth = fixture().true_error_rel(gains), predicted = fixture().predicted_rel(gains);
  std::printf("El Centro, gains (%g, %g, %g): predicted %.3f %%, true %.3f %%\n", gains.kd,
              gains.kv, gains.ka, 100 * predicted, 100 * truth);
  EXPECT_NEAR(predicted / truth, 1.0, tolerance);
}

TEST(PredictionAgainstSimulation, DefaultGainsElCentroWithin15Percent) {
  // Sensor noise the loop passes on dominates here (1.5 % of the record's rms above 100 Hz).
  expect_prediction({1.0, 0.5, 0.25}, 0.15);
}

TEST(PredictionAgainstSimulation, SeismicGainsElCentroWithin35Percent) {
  // With Ka = 0.05 little noise passes, and a deterministic 1-10 Hz residual of FL that the
  // model does not hold (about 0.5 % of the rms, proportional to the level) weighs more: with
  // the 16 x 20 s identification of build/tests/bench/seismic_goals the prediction reads
  // 0.80 % against 1.12 % true; here (8 x 10 s) 0.88 % against 0.88 %.
  expect_prediction({2.0, 1.0, 0.05}, 0.35);
}

}  // namespace
}  // namespace shakelab::jobs

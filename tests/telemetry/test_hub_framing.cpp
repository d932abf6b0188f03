// Hub framing: one frame per 1/frame_rate of loop time, per-client decimation with one
// serialisation per factor, and the phase rule of api::signals_to_json (sample k*decimate of
// the job) across frame and job boundaries.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "fake_client.hpp"
#include "server/telemetry/hub.hpp"

namespace shakelab::server::telemetry {
namespace {

using testing::FakeClient;
using testing::indexed_sample;

constexpr double kLoopHz = 10000.0;
constexpr double kDt = 1.0 / kLoopHz;

HubSettings settings(double max_rate_hz = kLoopHz) {
  HubSettings s;
  s.loop_rate_hz = kLoopHz;
  s.frame_rate_hz = 25.0;  // 400 loop samples per frame
  s.max_sample_rate_hz = max_rate_hz;
  return s;
}

// Pushes samples [first, first+n) of one job in irregular chunks, as the pump does.
void push_indexed(Hub& hub, std::size_t first, std::size_t n, rt::JobKind type, long long job) {
  std::vector<Sample> buf;
  std::size_t i = first;
  std::size_t chunk = 1;
  while (i < first + n) {
    const std::size_t m = std::min(chunk, first + n - i);
    buf.clear();
    for (std::size_t k = 0; k < m; ++k) buf.push_back(indexed_sample(i + k, kDt));
    hub.push(buf.data(), buf.size(), type, job);
    i += m;
    chunk = (chunk * 7 + 3) % 523 + 1;  // 1, 11, 81, ... : chunk ends fall anywhere in a frame
  }
}

TEST(HubFraming, OneFramePerFramePeriodOfLoopTime) {
  Hub hub(settings());
  auto c = std::make_shared<FakeClient>(kLoopHz);
  hub.add(c);
  push_indexed(hub, 0, 4000, rt::JobKind::kRun, 1);  // 0.4 s of loop time
  const auto frames = c->parsed_frames();
  ASSERT_EQ(frames.size(), 10u);  // 0.4 s * 25 frames/s, none held back: 4000 = 10 * 400
  for (std::size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(frames[f]["type"], "frame");
    EXPECT_EQ(frames[f]["seq"].get<std::uint64_t>(), f);
    EXPECT_EQ(frames[f]["samples"]["a"].size(), 400u) << "frame " << f;
    EXPECT_NEAR(frames[f]["t0_s"].get<double>(), 0.04 * static_cast<double>(f), 1e-12);
    EXPECT_DOUBLE_EQ(frames[f]["dt_s"].get<double>(), kDt);
    EXPECT_EQ(frames[f]["job"]["type"], "run");
    EXPECT_EQ(frames[f]["job"]["id"], 1);
    // The running RMS is the last sample's of the frame.
    EXPECT_DOUBLE_EQ(frames[f]["rms_error_m_s2"].get<double>(), (400.0 * (f + 1) - 1) / 1000.0);
  }
  // A partial frame waits for the rest of its period, or for flush() at the end of a job.
  push_indexed(hub, 4000, 150, rt::JobKind::kRun, 1);
  EXPECT_EQ(c->parsed_frames().size(), 10u);
  hub.flush();
  const auto after = c->parsed_frames();
  ASSERT_EQ(after.size(), 11u);
  EXPECT_EQ(after.back()["samples"]["a"].size(), 150u);
  EXPECT_EQ(hub.frames_built(), 11u);
}

TEST(HubFraming, PerClientDecimationSerialisedOncePerFactor) {
  Hub hub(settings(1000.0));
  // 1000 Hz -> factor 10; 500 -> 20; 333 -> 30 (clamped to 333.33 Hz); 5000 -> clamped to 1000.
  auto c1000 = std::make_shared<FakeClient>(1000.0);
  auto c1000b = std::make_shared<FakeClient>(1000.0);
  auto c500 = std::make_shared<FakeClient>(500.0);
  auto c333 = std::make_shared<FakeClient>(333.0);
  auto c5000 = std::make_shared<FakeClient>(5000.0);
  for (const auto& c : {c1000, c1000b, c500, c333, c5000}) hub.add(c);
  EXPECT_DOUBLE_EQ(hub.clamp_rate(333.0), kLoopHz / 30.0);
  EXPECT_DOUBLE_EQ(hub.clamp_rate(5000.0), 1000.0);
  EXPECT_DOUBLE_EQ(hub.clamp_rate(0.01), 1.0);

  push_indexed(hub, 0, 2000, rt::JobKind::kRun, 3);
  ASSERT_EQ(c1000->frames.size(), 5u);
  for (std::size_t f = 0; f < 5; ++f) {
    // Same factor: the very same serialised text is shared, not rebuilt per client.
    EXPECT_EQ(c1000->frames[f].get(), c1000b->frames[f].get());
    EXPECT_EQ(c1000->frames[f].get(), c5000->frames[f].get());
    EXPECT_NE(c1000->frames[f].get(), c500->frames[f].get());
  }
  const auto f1000 = c1000->parsed_frames();
  const auto f500 = c500->parsed_frames();
  const auto f333 = c333->parsed_frames();
  EXPECT_DOUBLE_EQ(f1000[0]["dt_s"].get<double>(), 10 * kDt);
  EXPECT_DOUBLE_EQ(f500[0]["dt_s"].get<double>(), 20 * kDt);
  EXPECT_DOUBLE_EQ(f333[0]["dt_s"].get<double>(), 30 * kDt);
  EXPECT_EQ(f1000[0]["samples"]["u"].size(), 40u);
  EXPECT_EQ(f500[0]["samples"]["u"].size(), 20u);
  // 400 is not a multiple of 30: frames carry 14 or 13 samples, 2000/30 -> 67 in all.
  std::size_t n333 = 0;
  for (const auto& f : f333) n333 += f["samples"]["u"].size();
  EXPECT_EQ(n333, 67u);
}

// Concatenated frames of a client equal the job's samples k*factor, k = 0, 1, ... (the rule of
// GET /runs/{id}/signals?decimate=factor), whatever the frame and chunk boundaries, and a job
// that starts mid-frame starts its own phase at its first sample.
TEST(HubFraming, ConcatenatedFramesEqualJobDecimatedFromItsFirstSample) {
  Hub hub(settings(1000.0));
  const std::vector<double> rates = {1000.0, 500.0, 333.0, 7.0};
  std::vector<std::shared_ptr<FakeClient>> clients;
  for (double r : rates) clients.push_back(std::make_shared<FakeClient>(r));
  for (const auto& c : clients) hub.add(c);

  push_indexed(hub, 0, 1234, rt::JobKind::kRun, 0);  // idle samples before the job: not part of it
  const std::size_t job_n = 7777;
  // The job's own sample k carries index 1000000 + k.
  push_indexed(hub, 1000000, job_n, rt::JobKind::kRun, 42);
  hub.flush();
  push_indexed(hub, 0, 500, rt::JobKind::kRun, 0);  // idle again after it
  hub.flush();

  for (std::size_t ci = 0; ci < clients.size(); ++ci) {
    const double rate = hub.clamp_rate(rates[ci]);
    const auto factor = static_cast<std::size_t>(std::llround(kLoopHz / rate));
    std::vector<double> a, x, u, t;
    std::size_t next_first = 0;
    for (const auto& f : clients[ci]->parsed_frames()) {
      if (!f["job"].is_object() || f["job"]["id"] != 42) continue;
      // first_index counts decimated samples of the job: frames tile the decimated stream.
      EXPECT_EQ(f["first_index"].get<std::size_t>(), next_first);
      for (double v : f["samples"]["a"]) a.push_back(v);
      for (double v : f["samples"]["x"]) x.push_back(v);
      for (double v : f["samples"]["u"]) u.push_back(v);
      next_first = a.size();
      if (!f["samples"]["a"].empty())
        EXPECT_DOUBLE_EQ(f["t0_s"].get<double>(), (f["samples"]["a"][0].get<double>() - 0.5) * kDt);
    }
    const std::size_t expect_n = (job_n + factor - 1) / factor;
    ASSERT_EQ(a.size(), expect_n) << "rate " << rates[ci];
    for (std::size_t k = 0; k < expect_n; ++k) {
      const double idx = 1000000.0 + static_cast<double>(k * factor);
      ASSERT_DOUBLE_EQ(a[k], idx + 0.5) << "rate " << rates[ci] << " k " << k;
      ASSERT_DOUBLE_EQ(x[k], 2 * idx);
      ASSERT_DOUBLE_EQ(u[k], 5 * idx);
    }
  }
}

TEST(HubFraming, FramesNeverMixJobs) {
  Hub hub(settings());
  auto c = std::make_shared<FakeClient>(kLoopHz);
  hub.add(c);
  push_indexed(hub, 0, 250, rt::JobKind::kIdentification, 1);
  push_indexed(hub, 250, 250, rt::JobKind::kRun, 1);  // same id, other type: still another job
  push_indexed(hub, 500, 100, rt::JobKind::kRun, 2);
  hub.flush();
  const auto frames = c->parsed_frames();
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0]["job"]["type"], "identification");
  EXPECT_EQ(frames[0]["samples"]["a"].size(), 250u);
  EXPECT_EQ(frames[1]["job"]["type"], "run");
  EXPECT_EQ(frames[1]["samples"]["a"].size(), 250u);
  EXPECT_EQ(frames[2]["job"]["id"], 2);
  EXPECT_EQ(frames[2]["samples"]["a"][0], 500.5);
}

}  // namespace
}  // namespace shakelab::server::telemetry

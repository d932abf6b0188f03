// The one Prometheus text writer: exactly the exposition format's lines (HELP only when given,
// TYPE always), integers as integers, doubles as iostreams print them, label values escaped.
#include <gtest/gtest.h>

#include <cstdint>

#include "server/metrics/prometheus.hpp"

namespace shakelab::server::metrics {
namespace {

TEST(PrometheusText, FamiliesSamplesAndSummaries) {
  PrometheusText p;
  p.counter("shakelab_loop_cycles_total", std::uint64_t{123456789012},
            "Cycles executed by the real-time loop.");
  p.gauge("shakelab_io_connected", 1);
  p.family("shakelab_table_state", "gauge");
  p.sample("shakelab_table_state", {{"state", "idle"}}, 0);
  p.sample("shakelab_jobs_total", {{"type", "run"}, {"state", "completed"}}, 3ull);
  rt::LatencySummary s;
  s.count = 7;
  s.p50_s = 1.25e-6;
  s.p99_s = 0.5;
  s.p999_s = 2.0;
  s.max_s = 1.0 / 3.0;
  p.summary("shakelab_loop_compute_seconds", s);
  EXPECT_EQ(p.str(),
            "# HELP shakelab_loop_cycles_total Cycles executed by the real-time loop.\n"
            "# TYPE shakelab_loop_cycles_total counter\n"
            "shakelab_loop_cycles_total 123456789012\n"
            "# TYPE shakelab_io_connected gauge\n"
            "shakelab_io_connected 1\n"
            "# TYPE shakelab_table_state gauge\n"
            "shakelab_table_state{state=\"idle\"} 0\n"
            "shakelab_jobs_total{type=\"run\",state=\"completed\"} 3\n"
            "# TYPE shakelab_loop_compute_seconds summary\n"
            "shakelab_loop_compute_seconds{quantile=\"0.5\"} 1.25e-06\n"
            "shakelab_loop_compute_seconds{quantile=\"0.99\"} 0.5\n"
            "shakelab_loop_compute_seconds{quantile=\"0.999\"} 2\n"
            "shakelab_loop_compute_seconds{quantile=\"1\"} 0.333333\n"
            "shakelab_loop_compute_seconds_count 7\n");
}

TEST(PrometheusText, LabelValuesAreEscaped) {
  PrometheusText p;
  p.sample("m", {{"route", "a\\b\"c\nd"}}, 1);
  EXPECT_EQ(p.str(), "m{route=\"a\\\\b\\\"c\\nd\"} 1\n");
}

}  // namespace
}  // namespace shakelab::server::metrics

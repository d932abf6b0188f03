#pragma once
/// @file Views of a hardware plant's I/O link: the `loop.io` object of GET /api/v1/table and
/// the shakelab_io_* lines of /metrics.
#include <ostream>

#include <nlohmann/json.hpp>

#include "engine/io/link_figures.hpp"
#include "engine/rt/interlocks.hpp"
#include "server/metrics/prometheus.hpp"

namespace shakelab::server::lab {

/// {"connected", "mode", "unit_id", "session_id", "unit_state", "fault", "handshakes",
///  "cycles", "fresh", "missed", "late", "lost", "duplicate", "corrupt", "rejected",
///  "retransmits", "send_errors", "over_range", "longest_missed_burst", "faults",
///  "rtt_us": {"p50", "p99", "p999", "max", "count"}}
[[nodiscard]] nlohmann::json link_json(const io::LinkFigures& l);
/// Prometheus lines (counters, gauges and the round-trip summary in seconds).
void write_link_metrics(metrics::PrometheusText& p, const io::LinkFigures& l);
/// "missed", "unit_state", ... as an operator reads it.
[[nodiscard]] const char* describe(io::LinkFault f);
/// api::trip_detail, and for an io trip with a link what the link saw (why it tripped, its
/// missed, late and corrupt counts). `link` may be null.
[[nodiscard]] std::string trip_text(const rt::Trip& t, const io::LinkMonitor* link);

}  // namespace shakelab::server::lab

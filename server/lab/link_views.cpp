#include "server/lab/link_views.hpp"

#include <sstream>

#include "api/mapping.hpp"
#include "engine/io/io_protocol.hpp"

namespace shakelab::server::lab {

nlohmann::json link_json(const io::LinkFigures& l) {
  return {{"connected", l.connected},
          {"mode", l.lockstep ? "lockstep" : "realtime"},
          {"unit_id", l.unit_id},
          {"session_id", l.session_id},
          {"unit_state", io::proto::to_string(static_cast<io::proto::UnitState>(l.unit_state))},
          {"fault", io::to_string(l.fault)},
          {"handshakes", l.handshakes},
          {"cycles", l.cycles},
          {"fresh", l.fresh},
          {"missed", l.missed},
          {"late", l.late},
          {"lost", l.lost()},
          {"duplicate", l.duplicate},
          {"corrupt", l.corrupt},
          {"rejected", l.rejected},
          {"retransmits", l.retransmits},
          {"send_errors", l.send_errors},
          {"over_range", l.over_range},
          {"longest_missed_burst", l.longest_missed_burst},
          {"faults", l.faults},
          {"rtt_us",
           {{"p50", l.rtt.p50_s * 1e6},
            {"p99", l.rtt.p99_s * 1e6},
            {"p999", l.rtt.p999_s * 1e6},
            {"max", l.rtt.max_s * 1e6},
            {"count", l.rtt.count}}}};
}

void write_link_metrics(metrics::PrometheusText& p, const io::LinkFigures& l) {
  auto counter = [&](const char* name, const char* help, std::uint64_t v) {
    p.counter(std::string("shakelab_io_") + name + "_total", v, help);
  };
  counter("cycles", "Commands sent to the I/O unit (one per cycle).", l.cycles);
  counter("fresh", "Cycles whose reading came back before the deadline.", l.fresh);
  counter("missed", "Cycles without a fresh reading.", l.missed);
  counter("late", "Readings that came after their cycle's deadline.", l.late);
  counter("lost", "Missed cycles whose reading never came.", l.lost());
  counter("duplicate", "Readings of a cycle already answered.", l.duplicate);
  counter("corrupt", "Datagrams failing length, CRC, magic, version or fields.", l.corrupt);
  counter("rejected", "Valid datagrams of another session, unit or type.", l.rejected);
  counter("retransmits", "Lockstep commands sent again.", l.retransmits);
  counter("handshakes", "Sessions opened with the unit.", l.handshakes);
  counter("faults", "Times the link went into fault.", l.faults);
  p.gauge("shakelab_io_longest_missed_burst", l.longest_missed_burst);
  p.gauge("shakelab_io_connected", l.connected ? 1 : 0);
  p.summary("shakelab_io_round_trip_seconds", l.rtt);
}

const char* describe(io::LinkFault f) {
  switch (f) {
    case io::LinkFault::kNone:
      return "the link is healthy";
    case io::LinkFault::kNotConnected:
      return "no session with the I/O unit";
    case io::LinkFault::kMissed:
      return "plant.udp.max_missed cycles in a row without a reading";
    case io::LinkFault::kUnitState:
      return "the I/O unit stopped following commands (its watchdog, or a stop)";
    case io::LinkFault::kLinkLost:
      return "no reply within plant.udp.lockstep_timeout_ms";
  }
  return "unknown";
}

std::string trip_text(const rt::Trip& t, const io::LinkMonitor* link) {
  if (t.reason != rt::TripReason::kIo || link == nullptr) return api::trip_detail(t);
  const io::LinkFigures l = link->link_figures();
  std::ostringstream d;
  d << "io: " << describe(l.fault) << " (" << static_cast<long>(t.value)
    << " cycles without a fresh reading; link: " << l.missed << " missed, " << l.late << " late, "
    << l.corrupt << " corrupt of " << l.cycles << " cycles)";
  return d.str();
}

}  // namespace shakelab::server::lab

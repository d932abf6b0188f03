#pragma once
/// @file Figures of a hardware plant's I/O link, for the loop figures (/table, /metrics): what
/// came back on time, late, twice, corrupt or not at all, and the round-trip latency. A plant
/// with a link implements LinkMonitor; the simulator has none.
#include <cstdint>

#include "engine/rt/loop_stats.hpp"

namespace shakelab::io {

/// Why the link is in fault (Measurements::io_fault).
enum class LinkFault : std::uint8_t {
  kNone,
  kNotConnected,  ///< no session (the handshake failed or was never made)
  kMissed,        ///< max_missed consecutive cycles without a reading
  kUnitState,     ///< the unit is not following commands (its watchdog tripped, or stopped)
  kLinkLost,      ///< lockstep: no reply within lockstep_timeout_s
};
/// "none" | "not_connected" | "missed" | "unit_state" | "link_lost".
[[nodiscard]] const char* to_string(LinkFault f) noexcept;

/// One snapshot. Counters are since the plant was created; every cycle is exactly one of
/// fresh or missed; late, duplicate, corrupt and rejected count datagrams.
struct LinkFigures {
  bool connected = false;
  bool lockstep = false;
  std::uint32_t unit_id = 0;
  std::uint32_t session_id = 0;
  std::uint8_t unit_state = 0;    ///< proto::UnitState of the last sample
  std::uint8_t unit_status = 0;   ///< proto::kStatus* flags of the last sample
  std::uint64_t handshakes = 0;   ///< sessions opened
  std::uint64_t cycles = 0;       ///< commands sent (one per cycle)
  std::uint64_t fresh = 0;        ///< cycles whose reading came back before the deadline
  std::uint64_t missed = 0;       ///< cycles without it (the last good reading, flagged stale)
  std::uint64_t late = 0;         ///< readings that came after their cycle's deadline
  std::uint64_t duplicate = 0;    ///< readings of a cycle already answered
  std::uint64_t corrupt = 0;      ///< datagrams failing length, CRC, magic, version or fields
  std::uint64_t rejected = 0;     ///< valid datagrams of another session, unit or type
  std::uint64_t retransmits = 0;  ///< lockstep: commands sent again after retransmit_s
  std::uint64_t send_errors = 0;  ///< sends the kernel refused
  std::uint64_t over_range = 0;   ///< channel readings out of range (faulted or clamped)
  std::uint64_t longest_missed_burst = 0;
  std::uint64_t faults = 0;  ///< times the link went into fault
  LinkFault fault = LinkFault::kNone;
  /// Command sent -> its reading received, for every first answer (late ones included, so the
  /// tail is the link's, not cut at the reply deadline).
  rt::LatencySummary rtt;
  /// Missed cycles whose reading never came at all (missed - late, never below 0).
  [[nodiscard]] std::uint64_t lost() const noexcept { return missed > late ? missed - late : 0; }
};

/// Implemented by plants with an I/O link. link_figures() may be called from any thread.
class LinkMonitor {
 public:
  virtual ~LinkMonitor() = default;
  [[nodiscard]] virtual LinkFigures link_figures() const noexcept = 0;
};

}  // namespace shakelab::io

#pragma once
/// @file UdpPlant: a real-time I/O unit on an Ethernet link behind the io::Plant interface,
/// speaking the protocol of docs/io-protocol.md. Everything protocol-specific stays in here;
/// what leaves it is io::Measurements in SI, exactly as from the simulator.
///
/// Per cycle, advance() sends the command of cycle k and waits for the unit's reading that
/// answers it, which read() returns in cycle k+1:
///  - realtime session: busy-polls a non-blocking socket for 50 us after the send, then
///    sleeps in ppoll until the datagram or reply_timeout_s after the send (a thread spinning
///    through every period would be throttled by the kernel). A reading not back by then is
///    missed: read() returns the last good one again,
///    flagged with Measurements::stale_cycles and counted; max_missed in a row, a unit that
///    is not following commands (its watchdog, a stop) or no session at all set
///    Measurements::io_fault (the `io` interlock). From the fault until reset(), only fresh
///    readings carry numbers; every other cycle reads NaN, so a stop never acts on old data.
///  - lockstep session (an emulator, the loop in fast pacing): waits for every reply,
///    retransmitting the command every retransmit_s (the unit answers a repeated cycle from
///    its cache, without stepping again), and declares the link lost after
///    lockstep_timeout_s. The run is then deterministic.
/// The cycle allocates nothing and never logs; the socket, buffers and figures are made in
/// the constructor.
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "engine/io/channel_map.hpp"
#include "engine/io/io_protocol.hpp"
#include "engine/io/link_figures.hpp"
#include "engine/io/measurements.hpp"
#include "engine/io/plant.hpp"
#include "engine/io/udp_socket.hpp"
#include "engine/rt/loop_stats.hpp"

namespace shakelab::io {

struct UdpPlantConfig {
  std::string unit = "127.0.0.1:9500";  ///< HOST:PORT where the unit listens
  std::string local = "0.0.0.0:0";      ///< HOST:PORT to bind (port 0: any)
  ChannelMap channels;                  ///< the unit's analog inputs, in order
  double dt_s = 1e-4;                   ///< control period = the unit's cycle period
  double valve_limit_v = 10.0;          ///< commands are saturated here before sending
  proto::SessionMode mode = proto::SessionMode::kRealtime;
  std::uint32_t unit_id = 0;         ///< the unit expected; 0 = whichever answers
  int max_missed = 5;                ///< consecutive missed cycles that set io_fault
  double reply_timeout_s = 60e-6;    ///< realtime: wait this long after each send
  double lockstep_timeout_s = 2.0;   ///< lockstep: no reply this long = link lost
  double retransmit_s = 0.02;        ///< lockstep: resend an unanswered command this often
  double handshake_timeout_s = 2.0;  ///< HELLO retried every 50 ms until this
  /// Throws std::invalid_argument naming the offending value.
  void validate() const;
};

/// The handshake failed: `what()` says why in an operator's words ("the unit at ... speaks
/// protocol version 2; this controller speaks 1").
class HandshakeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class UdpPlant final : public Plant, public LinkMonitor {
 public:
  /// Opens and connects the socket; no datagram is sent yet. Throws std::invalid_argument
  /// (config) or std::system_error (socket). Not RT.
  explicit UdpPlant(const UdpPlantConfig& config);
  ~UdpPlant() override;  ///< close()
  UdpPlant(const UdpPlant&) = delete;
  UdpPlant& operator=(const UdpPlant&) = delete;

  /// Opens a session: HELLO (version, channel count, cycle period, mode; in lockstep also
  /// "reset the emulated table") until a HELLO_ACK, then checks it. Throws HandshakeError
  /// before any motion when the unit refuses, speaks another version, has other channels or
  /// another period, or does not answer within handshake_timeout_s. Not RT.
  void connect();
  /// Ends the session: a few COMMANDs with the stop flag (the unit ramps its valve to 0 V
  /// and holds). Idempotent. Not RT.
  void close() noexcept;

  /// Opens a new session (each job has its own: cycles from 1, time from 0, io_fault
  /// cleared). In lockstep the emulator's table is put back at rest and its noise reseeded,
  /// so each job is reproducible; a realtime unit's table stays where it is (the loop has
  /// been holding it). Throws HandshakeError.
  void reset() override;
  [[nodiscard]] Measurements read() const noexcept override { return meas_; }
  void write(double valve_v) noexcept override;
  void advance() noexcept override;
  [[nodiscard]] double dt_s() const noexcept override { return cfg_.dt_s; }
  [[nodiscard]] PlantKind kind() const noexcept override { return PlantKind::kHardware; }
  /// Fast pacing only in a lockstep session.
  [[nodiscard]] bool supports_fast_pacing() const noexcept override {
    return cfg_.mode == proto::SessionMode::kLockstep;
  }

  [[nodiscard]] LinkFigures link_figures() const noexcept override;
  [[nodiscard]] const UdpPlantConfig& config() const noexcept { return cfg_; }
  /// What the unit said about itself at the last handshake.
  [[nodiscard]] const proto::HelloAck& unit_info() const noexcept { return ack_; }

 private:
  void handshake(bool reset_plant);
  bool wait_reply(std::uint64_t k, std::int64_t t_send_ns) noexcept;
  /// 1: the fresh reading of cycle k; 0: nothing useful.
  int take(long n, std::uint64_t k, std::int64_t t_send_ns) noexcept;
  void apply_sample(const proto::Sample& s) noexcept;
  void mark_missed() noexcept;
  void set_fault(LinkFault f) noexcept;
  bool send_command(std::uint64_t k, std::uint32_t flags) noexcept;

  UdpPlantConfig cfg_;
  UdpSocket sock_;
  std::uint32_t period_ns_ = 100000;
  std::uint8_t tx_[proto::kCommandBytes] = {};
  std::uint8_t rx_[proto::kMaxDatagramBytes + 64] = {};  // room to see oversize datagrams
  proto::HelloAck ack_{};
  proto::Reading reading_{};  // decode scratch

  Measurements meas_{};
  double cmd_v_ = 0.0;
  std::uint32_t session_id_ = 0;
  std::uint64_t seq_ = 1;            // next command's cycle number
  std::uint64_t answered_seq_ = 0;   // highest cycle answered by the unit
  std::uint64_t answered_mask_ = 0;  // bit d: cycle answered_seq_ - d was answered
  std::int64_t sent_ns_[64] = {};    // send time of cycle k at k % 64, for late round trips
  std::uint64_t cycles_ = 0;         // since reset(): the time base
  std::uint32_t streak_ = 0;         // consecutive missed cycles
  bool connected_ = false;
  bool io_fault_ = false;

  // Figures: written by the cycle's thread only, read from anywhere.
  struct Counters {
    std::atomic<std::uint64_t> handshakes{0}, cycles{0}, fresh{0}, missed{0}, late{0}, duplicate{0},
        corrupt{0}, rejected{0}, retransmits{0}, send_errors{0}, over_range{0}, longest_burst{0},
        faults{0};
    std::atomic<std::uint32_t> session_id{0}, unit_id{0};
    std::atomic<std::uint8_t> unit_state{0}, unit_status{0}, fault{0};
    std::atomic<bool> connected{false};
  } fig_;
  rt::LatencyHistogram rtt_;
};

}  // namespace shakelab::io

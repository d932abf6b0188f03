#pragma once
/// @file IoUnit: an I/O unit emulator. The simulated plant (the same engine code as the
/// in-process simulator) behind the protocol of docs/io-protocol.md, with a unit's own
/// safety: a watchdog that ramps the valve output to 0 V when no valid command arrives in
/// time and holds the table at rest there, latched until a new session. A stand-in for a
/// real unit in tests, demos and controller commissioning.
///
/// The unit is clocked by the commands while a session follows them: each new command is
/// one period of the plant with that command held (a gap in the cycle numbers is first
/// caught up with the previous output held), answered by the sample at its end. Without
/// commands (a tripped watchdog, a stop) it runs on its own clock, one step per period of
/// wall-clock time, until the table is at rest.
///
/// The logic is kept apart from the socket: on_datagram() and on_time() take the time as an
/// argument, so tests drive it with a fake clock; serve_io_unit() is the process's loop.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include "engine/io/channel_map.hpp"
#include "engine/io/io_protocol.hpp"
#include "engine/io/simulated_plant.hpp"
#include "engine/io/udp_socket.hpp"
#include "engine/plant/plant_params.hpp"

namespace shakelab::io {

struct IoUnitConfig {
  plant::PlantParams plant;
  ChannelMap channels;  ///< the controller's map: SI -> volts through each channel's ADC
  NoiseSettings noise;  ///< seeded at start and at every HELLO asking for a reset
  std::uint32_t unit_id = 1;
  double watchdog_s = 5e-3;  ///< realtime: no valid command this long trips the watchdog
  double ramp_s = 0.1;       ///< cosine ramp of the valve output to 0 V (long against 41 ms)
  /// Lockstep: the emulated time stands still between commands, so the watchdog counts
  /// wall-clock time without commands against this (the controller is gone).
  double lockstep_timeout_s = 1.0;
  double rest_velocity_m_s = 1e-3;  ///< "at rest": |table velocity| below this ...
  double rest_hold_s = 0.1;         ///< ... this long
  std::uint32_t capabilities = proto::kCapRealtime | proto::kCapLockstep | proto::kCapEmulator;
  /// Throws std::invalid_argument naming the value.
  void validate() const;
};

enum class UnitEventType : std::uint8_t {
  kSessionOpened,
  kSessionRefused,
  kWatchdogTripped,  ///< realtime: no valid command for watchdog_s
  kLockstepTimeout,  ///< lockstep: none for lockstep_timeout_s (controller idle or gone)
  kStopRequested,    ///< a command with the stop flag
  kValveAtZero,      ///< the ramp reached 0 V
  kTableAtRest,      ///< after a trip or stop: the table at rest, stepping ends
};
[[nodiscard]] const char* to_string(UnitEventType t) noexcept;

struct UnitEvent {
  UnitEventType type = UnitEventType::kSessionOpened;
  std::int64_t wall_ns = 0;           ///< the unit's monotonic clock
  double since_last_command_s = 0.0;  ///< wall-clock time since the last valid command
  double plant_t_s = 0.0;             ///< emulated time since the session opened
  double x_m = 0.0;                   ///< true table displacement
  double v_m_s = 0.0;                 ///< true table velocity
  double valve_v = 0.0;               ///< the unit's valve output
  double max_abs_x_m = 0.0;           ///< largest |x| since the trip or stop began
  double end_stop_contact_m = 0.0;    ///< where the end-stop buffer engages
  std::uint32_t session_id = 0;
  proto::SessionMode mode = proto::SessionMode::kRealtime;
  proto::HelloResult result = proto::HelloResult::kAccepted;
};

/// Datagram counters of the unit.
struct UnitCounters {
  std::uint64_t commands = 0;    ///< new commands applied
  std::uint64_t duplicates = 0;  ///< repeated commands answered from the cache
  std::uint64_t stale = 0;       ///< commands older than the last one, dropped
  std::uint64_t gap_cycles = 0;  ///< cycles caught up because their commands never came
  std::uint64_t corrupt = 0;     ///< undecodable datagrams and invalid commands
  std::uint64_t rejected = 0;    ///< valid datagrams of no open session
};

class IoUnit {
 public:
  /// Throws std::invalid_argument on a bad configuration. Starts idle, the table at rest.
  explicit IoUnit(const IoUnitConfig& config);

  /// One datagram from `from` at `now_ns`. Writes the answer into `reply` (at least
  /// proto::kMaxDatagramBytes) and returns its size; 0 for no answer. Allocation-free.
  std::size_t on_datagram(std::span<const std::uint8_t> in, const Endpoint& from,
                          std::int64_t now_ns, std::span<std::uint8_t> reply) noexcept;
  /// Advances the unit's own clock to `now_ns`: the watchdog, and the steps of a stop.
  void on_time(std::int64_t now_ns) noexcept;
  /// When on_time() is next due (INT64_MAX: nothing pending).
  [[nodiscard]] std::int64_t next_deadline_ns() const noexcept;
  /// Oldest event not yet taken; false when none.
  bool pop_event(UnitEvent& e) noexcept;

  [[nodiscard]] proto::UnitState state() const noexcept { return state_; }
  [[nodiscard]] const SimulatedPlant& plant() const noexcept { return plant_; }
  [[nodiscard]] const UnitCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] double valve_output_v() const noexcept { return out_v_; }
  [[nodiscard]] const IoUnitConfig& config() const noexcept { return cfg_; }

 private:
  std::size_t on_hello(const proto::Hello& h, const Endpoint& from, std::int64_t now,
                       std::span<std::uint8_t> reply) noexcept;
  std::size_t on_command(const proto::Command& c, const Endpoint& from, std::int64_t now,
                         std::span<std::uint8_t> reply) noexcept;
  std::size_t answer_hello(const proto::Hello& h, proto::HelloResult why, std::int64_t now,
                           std::span<std::uint8_t> reply) noexcept;
  std::size_t encode_reading(std::uint64_t seq, std::span<std::uint8_t> reply) noexcept;
  void fill_sample(proto::Sample& s) const noexcept;
  void step(double valve_v) noexcept;
  void begin_stop(UnitEventType why, std::int64_t now) noexcept;
  UnitEvent& emit(UnitEventType type, std::int64_t now) noexcept;
  [[nodiscard]] double ramp_value(std::uint64_t k) const noexcept;

  IoUnitConfig cfg_;
  SimulatedPlant plant_;
  double contact_m_ = 0.0;
  std::uint32_t period_ns_ = 100000;
  std::uint64_t ramp_cycles_ = 1000;
  std::uint64_t rest_cycles_needed_ = 1000;

  proto::UnitState state_ = proto::UnitState::kIdle;
  proto::SessionMode mode_ = proto::SessionMode::kRealtime;
  std::uint32_t session_id_ = 0;
  Endpoint peer_{};
  std::uint64_t last_seq_ = 0;    // last command applied
  std::uint64_t tick_ = 0;        // periods since the session opened
  std::int64_t last_cmd_ns_ = 0;  // wall clock of the last valid command
  double out_v_ = 0.0;            // valve output
  bool enabled_ = false;
  bool watchdog_tripped_ = false;
  bool stop_requested_ = false;
  bool gap_flag_ = false;

  // Own clock (after a trip or stop): steps since it began, the ramp's start value.
  std::int64_t own_t0_ns_ = 0;
  std::uint64_t own_steps_ = 0;
  double ramp_from_v_ = 0.0;
  std::uint64_t ramp_k_ = 0;  // disable ramp while a session runs
  std::uint64_t rest_count_ = 0;
  bool stepping_ = false;  // the own clock is running
  double max_abs_x_ = 0.0;

  std::uint8_t last_reply_[proto::kMaxDatagramBytes] = {};
  std::size_t last_reply_len_ = 0;

  static constexpr std::size_t kEventCapacity = 64;
  UnitEvent events_[kEventCapacity] = {};
  std::size_t ev_head_ = 0, ev_count_ = 0;
  UnitCounters counters_;
};

/// The unit's process loop: serves datagrams on `sock` and runs the unit's clock until
/// `stop` is set, handing each event to `on_event` (outside the unit's step).
void serve_io_unit(IoUnit& unit, UdpSocket& sock, const std::atomic<bool>& stop,
                   const std::function<void(const UnitEvent&)>& on_event);

}  // namespace shakelab::io

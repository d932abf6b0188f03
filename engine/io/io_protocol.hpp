#pragma once
/// @file The ShakeLab I/O-unit protocol (docs/io-protocol.md): fixed-layout little-endian UDP
/// datagrams between the controller and a real-time I/O unit. This header is the one
/// definition of the layout; encode() and decode() are allocation-free, exception-free and
/// RT-safe, and decode() treats its input as untrusted bytes (it is fuzzed).
///
/// Every datagram of every protocol version has the same envelope: bytes 0..3 the magic,
/// 4..5 the version, 6..7 the message type, and its last 4 bytes the CRC-32 (ISO-HDLC, as
/// zlib's crc32) of all bytes before them. Version 1 then has a 24-byte header, a payload
/// of fixed layout per type, and the CRC.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace shakelab::io::proto {

inline constexpr std::uint32_t kMagic = 0x4F494B53;  ///< bytes 'S' 'K' 'I' 'O' on the wire
inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 24;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kMaxChannels = 32;  ///< over-range flags are one 32-bit mask

enum class MessageType : std::uint16_t {
  kHello = 1,     ///< controller -> unit: open a session
  kHelloAck = 2,  ///< unit -> controller: accept or refuse it, with the unit's first sample
  kCommand = 3,   ///< controller -> unit: the servovalve command of cycle k
  kReading = 4,   ///< unit -> controller: the sample answering command k
};

/// How the unit is clocked in a session.
enum class SessionMode : std::uint8_t {
  kRealtime = 1,  ///< wall clock: one command per period, the unit's watchdog armed
  kLockstep = 2,  ///< emulators only: one step per command, the controller waits for each
};

/// HELLO_ACK result.
enum class HelloResult : std::uint16_t {
  kAccepted = 0,
  kVersionMismatch = 1,
  kChannelMismatch = 2,
  kPeriodMismatch = 3,
  kModeUnsupported = 4,
  kBusy = 5,  ///< another session is live (commands arriving within the watchdog time)
  kUnitIdMismatch = 6,
};

/// The unit's state as reported in every sample.
enum class UnitState : std::uint8_t {
  kIdle = 0,      ///< no session; valve output 0 V
  kReady = 1,     ///< session open, waiting for its first command; valve output 0 V
  kActive = 2,    ///< following commands
  kRampDown = 3,  ///< watchdog, stop or disable: ramping its valve output to 0 V
  kSafeHold = 4,  ///< valve output held at 0 V; latched until a new HELLO (watchdog, stop)
};

/// HELLO flags.
inline constexpr std::uint8_t kHelloResetPlant = 1u << 0;  ///< emulator: table to rest, reseed
/// COMMAND flags.
inline constexpr std::uint32_t kCmdEnable = 1u << 0;  ///< valve output follows the command
inline constexpr std::uint32_t kCmdStop = 1u << 1;    ///< end the session: ramp to 0 V, hold
/// Sample status flags.
inline constexpr std::uint8_t kStatusWatchdogTripped = 1u << 0;  ///< latched until a HELLO
inline constexpr std::uint8_t kStatusStopRequested = 1u << 1;
inline constexpr std::uint8_t kStatusEnabled = 1u << 2;
inline constexpr std::uint8_t kStatusCommandGap = 1u << 3;  ///< commands were missing
/// HELLO_ACK capabilities.
inline constexpr std::uint32_t kCapRealtime = 1u << 0;
inline constexpr std::uint32_t kCapLockstep = 1u << 1;
inline constexpr std::uint32_t kCapEmulator = 1u << 2;  ///< honours kHelloResetPlant

struct Header {
  std::uint16_t version = kVersion;
  MessageType type = MessageType::kHello;
  std::uint32_t unit_id = 0;     ///< the unit's serial; 0 in a HELLO means "any unit"
  std::uint32_t session_id = 0;  ///< chosen by the controller per HELLO, never 0
  std::uint64_t seq = 0;         ///< cycle number k (COMMAND, READING); 0 for HELLO(_ACK)
};

struct Hello {
  Header header;
  std::uint32_t cycle_period_ns = 100000;
  std::uint16_t channel_count = 0;
  SessionMode mode = SessionMode::kRealtime;
  std::uint8_t flags = 0;
};

/// What the unit saw and did in one cycle: raw channel readings in volts (after its ADC's
/// range clamp) and its status.
struct Sample {
  std::uint64_t tick = 0;  ///< periods the unit has applied since the session opened
  UnitState state = UnitState::kIdle;
  std::uint8_t status = 0;          ///< kStatus* flags
  std::uint16_t channel_count = 0;  ///< entries of volts[] that are on the wire
  std::uint32_t over_range = 0;     ///< bit i: channel i was outside its ADC range (clamped)
  double valve_out_v = 0.0;         ///< the unit's own servovalve output over this period
  std::array<double, kMaxChannels> volts{};
};

struct HelloAck {
  Header header;
  HelloResult result = HelloResult::kAccepted;
  std::uint16_t channel_count = 0;  ///< the unit's channels
  std::uint32_t capabilities = 0;   ///< kCap* flags
  std::uint32_t cycle_period_ns = 0;
  std::uint32_t watchdog_us = 0;  ///< no valid command this long -> ramp to 0 V
  std::uint32_t ramp_us = 0;      ///< length of that ramp
  double valve_limit_v = 0.0;     ///< the unit's output saturates at +/- this
  Sample sample;                  ///< channel_count 0 when refused
};

struct Command {
  Header header;
  double valve_v = 0.0;  ///< to hold from now until the next command
  std::uint32_t flags = 0;
};

struct Reading {
  Header header;  ///< seq = the command it answers
  Sample sample;
};

/// Exact datagram sizes of version 1.
inline constexpr std::size_t kHelloBytes = kHeaderBytes + 8 + kCrcBytes;
inline constexpr std::size_t kCommandBytes = kHeaderBytes + 16 + kCrcBytes;
inline constexpr std::size_t kSampleFixedBytes = 24;
inline constexpr std::size_t kAckFixedBytes = 32;
[[nodiscard]] constexpr std::size_t reading_bytes(std::size_t channels) noexcept {
  return kHeaderBytes + kSampleFixedBytes + 8 * channels + kCrcBytes;
}
[[nodiscard]] constexpr std::size_t hello_ack_bytes(std::size_t channels) noexcept {
  return kHeaderBytes + kAckFixedBytes + kSampleFixedBytes + 8 * channels + kCrcBytes;
}
inline constexpr std::size_t kMaxDatagramBytes = hello_ack_bytes(kMaxChannels);

enum class DecodeError : std::uint8_t {
  kNone,
  kTooShort,  ///< shorter than the smallest envelope
  kBadCrc,    ///< CRC-32 mismatch
  kBadMagic,
  kVersion,  ///< another protocol version (its number is in Envelope::version)
  kUnknownType,
  kWrongType,  ///< a valid message, but not of the type asked for
  kBadLength,  ///< not the exact size of its type (and channel count)
  kBadField,   ///< an enum out of range, a channel count above kMaxChannels, ...
};
[[nodiscard]] const char* to_string(DecodeError e) noexcept;
[[nodiscard]] const char* to_string(HelloResult r) noexcept;
[[nodiscard]] const char* to_string(UnitState s) noexcept;

/// The frozen part of any datagram (any version): checked CRC, magic, version and type.
struct Envelope {
  std::uint16_t version = 0;
  std::uint16_t type = 0;
};
/// Checks length, CRC and magic; fills `env` (also for another version). kVersion when the
/// version differs from kVersion.
[[nodiscard]] DecodeError decode_envelope(std::span<const std::uint8_t> in, Envelope& env) noexcept;

/// encode(): writes the datagram (header fields as given, version and type set) and returns
/// its size, or 0 when `out` is too small or a field is out of range (channel count).
std::size_t encode(const Hello& m, std::span<std::uint8_t> out) noexcept;
std::size_t encode(const HelloAck& m, std::span<std::uint8_t> out) noexcept;
std::size_t encode(const Command& m, std::span<std::uint8_t> out) noexcept;
std::size_t encode(const Reading& m, std::span<std::uint8_t> out) noexcept;

/// decode(): the whole datagram must be exactly one message of that type, version 1.
[[nodiscard]] DecodeError decode(std::span<const std::uint8_t> in, Hello& m) noexcept;
[[nodiscard]] DecodeError decode(std::span<const std::uint8_t> in, HelloAck& m) noexcept;
[[nodiscard]] DecodeError decode(std::span<const std::uint8_t> in, Command& m) noexcept;
[[nodiscard]] DecodeError decode(std::span<const std::uint8_t> in, Reading& m) noexcept;

/// CRC-32/ISO-HDLC (zlib's crc32) of `data`. RT-safe.
[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> data) noexcept;

}  // namespace shakelab::io::proto

#include "engine/io/io_protocol.hpp"

#include <zlib.h>

#include <bit>

#include "engine/io/io_enum_tables.hpp"

namespace shakelab::io::proto {
namespace {

// Little-endian field access by explicit shifts: independent of the host's byte order and of
// alignment, and defined for any input bytes.
void put16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put64(std::uint8_t* p, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putf64(std::uint8_t* p, double v) noexcept { put64(p, std::bit_cast<std::uint64_t>(v)); }
std::uint16_t get16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t get64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
double getf64(const std::uint8_t* p) noexcept { return std::bit_cast<double>(get64(p)); }

void put_header(std::uint8_t* p, const Header& h, MessageType type) noexcept {
  put32(p + 0, kMagic);
  put16(p + 4, kVersion);
  put16(p + 6, static_cast<std::uint16_t>(type));
  put32(p + 8, h.unit_id);
  put32(p + 12, h.session_id);
  put64(p + 16, h.seq);
}
void get_header(const std::uint8_t* p, Header& h) noexcept {
  h.version = get16(p + 4);
  h.type = static_cast<MessageType>(get16(p + 6));
  h.unit_id = get32(p + 8);
  h.session_id = get32(p + 12);
  h.seq = get64(p + 16);
}

std::size_t finish(std::uint8_t* p, std::size_t body) noexcept {
  put32(p + body, crc32({p, body}));
  return body + kCrcBytes;
}

void put_sample(std::uint8_t* p, const Sample& s) noexcept {
  put64(p + 0, s.tick);
  p[8] = static_cast<std::uint8_t>(s.state);
  p[9] = s.status;
  put16(p + 10, s.channel_count);
  put32(p + 12, s.over_range);
  putf64(p + 16, s.valve_out_v);
  for (std::size_t i = 0; i < s.channel_count; ++i) putf64(p + 24 + 8 * i, s.volts[i]);
}

// The sample block's channel count is read first, so the caller can check the length.
DecodeError get_sample(const std::uint8_t* p, std::size_t avail, Sample& s) noexcept {
  s.tick = get64(p + 0);
  const std::uint8_t state = p[8];
  if (state > static_cast<std::uint8_t>(UnitState::kSafeHold)) return DecodeError::kBadField;
  s.state = static_cast<UnitState>(state);
  s.status = p[9];
  s.channel_count = get16(p + 10);
  if (s.channel_count > kMaxChannels) return DecodeError::kBadField;
  if (avail != kSampleFixedBytes + 8 * static_cast<std::size_t>(s.channel_count))
    return DecodeError::kBadLength;
  s.over_range = get32(p + 12);
  s.valve_out_v = getf64(p + 16);
  s.volts.fill(0.0);
  for (std::size_t i = 0; i < s.channel_count; ++i) s.volts[i] = getf64(p + 24 + 8 * i);
  return DecodeError::kNone;
}

// Envelope, version and type of a message of `type`; on success `body` is the byte count
// between the header and the CRC.
DecodeError open(std::span<const std::uint8_t> in, MessageType type, std::size_t& body) noexcept {
  Envelope env;
  const DecodeError e = decode_envelope(in, env);
  if (e != DecodeError::kNone) return e;
  if (in.size() < kHeaderBytes + kCrcBytes) return DecodeError::kBadLength;
  if (env.type != static_cast<std::uint16_t>(type)) {
    return env.type >= 1 && env.type <= 4 ? DecodeError::kWrongType : DecodeError::kUnknownType;
  }
  body = in.size() - kHeaderBytes - kCrcBytes;
  return DecodeError::kNone;
}

}  // namespace

const char* to_string(DecodeError e) noexcept { return enum_name(e); }

const char* to_string(HelloResult r) noexcept { return enum_name(r); }

const char* to_string(UnitState s) noexcept { return enum_name(s); }

std::uint32_t crc32(std::span<const std::uint8_t> data) noexcept {
  // zlib takes a uInt length: datagrams are far below its range.
  return static_cast<std::uint32_t>(
      ::crc32(::crc32(0L, Z_NULL, 0), data.data(), static_cast<uInt>(data.size())));
}

DecodeError decode_envelope(std::span<const std::uint8_t> in, Envelope& env) noexcept {
  if (in.size() < 8 + kCrcBytes) return DecodeError::kTooShort;
  const std::size_t body = in.size() - kCrcBytes;
  if (crc32(in.first(body)) != get32(in.data() + body)) return DecodeError::kBadCrc;
  if (get32(in.data()) != kMagic) return DecodeError::kBadMagic;
  env.version = get16(in.data() + 4);
  env.type = get16(in.data() + 6);
  return env.version == kVersion ? DecodeError::kNone : DecodeError::kVersion;
}

std::size_t encode(const Hello& m, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kHelloBytes || m.channel_count > kMaxChannels) return 0;
  std::uint8_t* p = out.data();
  put_header(p, m.header, MessageType::kHello);
  put32(p + 24, m.cycle_period_ns);
  put16(p + 28, m.channel_count);
  p[30] = static_cast<std::uint8_t>(m.mode);
  p[31] = m.flags;
  return finish(p, kHelloBytes - kCrcBytes);
}

std::size_t encode(const HelloAck& m, std::span<std::uint8_t> out) noexcept {
  const std::size_t n = m.sample.channel_count;
  if (n > kMaxChannels || m.channel_count > kMaxChannels || out.size() < hello_ack_bytes(n))
    return 0;
  std::uint8_t* p = out.data();
  put_header(p, m.header, MessageType::kHelloAck);
  std::uint8_t* a = p + kHeaderBytes;
  put16(a + 0, static_cast<std::uint16_t>(m.result));
  put16(a + 2, m.channel_count);
  put32(a + 4, m.capabilities);
  put32(a + 8, m.cycle_period_ns);
  put32(a + 12, m.watchdog_us);
  put32(a + 16, m.ramp_us);
  put32(a + 20, 0);  // reserved
  putf64(a + 24, m.valve_limit_v);
  put_sample(a + kAckFixedBytes, m.sample);
  return finish(p, hello_ack_bytes(n) - kCrcBytes);
}

std::size_t encode(const Command& m, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kCommandBytes) return 0;
  std::uint8_t* p = out.data();
  put_header(p, m.header, MessageType::kCommand);
  putf64(p + 24, m.valve_v);
  put32(p + 32, m.flags);
  put32(p + 36, 0);  // reserved
  return finish(p, kCommandBytes - kCrcBytes);
}

std::size_t encode(const Reading& m, std::span<std::uint8_t> out) noexcept {
  const std::size_t n = m.sample.channel_count;
  if (n > kMaxChannels || out.size() < reading_bytes(n)) return 0;
  std::uint8_t* p = out.data();
  put_header(p, m.header, MessageType::kReading);
  put_sample(p + kHeaderBytes, m.sample);
  return finish(p, reading_bytes(n) - kCrcBytes);
}

DecodeError decode(std::span<const std::uint8_t> in, Hello& m) noexcept {
  std::size_t body = 0;
  if (const DecodeError e = open(in, MessageType::kHello, body); e != DecodeError::kNone) return e;
  if (in.size() != kHelloBytes) return DecodeError::kBadLength;
  const std::uint8_t* p = in.data();
  get_header(p, m.header);
  m.cycle_period_ns = get32(p + 24);
  m.channel_count = get16(p + 28);
  const std::uint8_t mode = p[30];
  if (m.channel_count == 0 || m.channel_count > kMaxChannels) return DecodeError::kBadField;
  if (mode != static_cast<std::uint8_t>(SessionMode::kRealtime) &&
      mode != static_cast<std::uint8_t>(SessionMode::kLockstep))
    return DecodeError::kBadField;
  m.mode = static_cast<SessionMode>(mode);
  m.flags = p[31];
  return DecodeError::kNone;
}

DecodeError decode(std::span<const std::uint8_t> in, HelloAck& m) noexcept {
  std::size_t body = 0;
  if (const DecodeError e = open(in, MessageType::kHelloAck, body); e != DecodeError::kNone)
    return e;
  if (body < kAckFixedBytes + kSampleFixedBytes) return DecodeError::kBadLength;
  const std::uint8_t* p = in.data();
  get_header(p, m.header);
  const std::uint8_t* a = p + kHeaderBytes;
  const std::uint16_t result = get16(a + 0);
  if (result > static_cast<std::uint16_t>(HelloResult::kUnitIdMismatch))
    return DecodeError::kBadField;
  m.result = static_cast<HelloResult>(result);
  m.channel_count = get16(a + 2);
  if (m.channel_count > kMaxChannels) return DecodeError::kBadField;
  m.capabilities = get32(a + 4);
  m.cycle_period_ns = get32(a + 8);
  m.watchdog_us = get32(a + 12);
  m.ramp_us = get32(a + 16);
  m.valve_limit_v = getf64(a + 24);
  const DecodeError e = get_sample(a + kAckFixedBytes, body - kAckFixedBytes, m.sample);
  if (e != DecodeError::kNone) return e;
  // An accepted session carries the unit's first sample of every channel; a refusal none.
  const std::uint16_t expect = m.result == HelloResult::kAccepted ? m.channel_count : 0;
  return m.sample.channel_count == expect ? DecodeError::kNone : DecodeError::kBadField;
}

DecodeError decode(std::span<const std::uint8_t> in, Command& m) noexcept {
  std::size_t body = 0;
  if (const DecodeError e = open(in, MessageType::kCommand, body); e != DecodeError::kNone)
    return e;
  if (in.size() != kCommandBytes) return DecodeError::kBadLength;
  const std::uint8_t* p = in.data();
  get_header(p, m.header);
  m.valve_v = getf64(p + 24);
  m.flags = get32(p + 32);
  return DecodeError::kNone;
}

DecodeError decode(std::span<const std::uint8_t> in, Reading& m) noexcept {
  std::size_t body = 0;
  if (const DecodeError e = open(in, MessageType::kReading, body); e != DecodeError::kNone)
    return e;
  if (body < kSampleFixedBytes) return DecodeError::kBadLength;
  get_header(in.data(), m.header);
  return get_sample(in.data() + kHeaderBytes, body, m.sample);
}

}  // namespace shakelab::io::proto

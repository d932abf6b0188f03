// The I/O-unit protocol: byte layout against vectors built independently (Python's struct and
// zlib, the same vectors docs/io-protocol.md shows), round trips of every message, and the
// decoder's refusal of every kind of damage.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/io/io_protocol.hpp"

namespace shakelab::io::proto {
namespace {

std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

std::vector<std::uint8_t> bytes(const std::uint8_t* p, std::size_t n) { return {p, p + n}; }

// Recomputes the trailing CRC after a deliberate edit, so the edit itself is what is tested.
void reseal(std::vector<std::uint8_t>& d) {
  const std::uint32_t c = crc32({d.data(), d.size() - 4});
  for (int i = 0; i < 4; ++i) d[d.size() - 4 + i] = static_cast<std::uint8_t>(c >> (8 * i));
}

Reading sample_reading() {
  Reading r;
  r.header.unit_id = 7;
  r.header.session_id = 0x12345678;
  r.header.seq = 42;
  r.sample.tick = 43;
  r.sample.state = UnitState::kActive;
  r.sample.status = kStatusEnabled;
  r.sample.channel_count = 2;
  r.sample.valve_out_v = 1.5;
  r.sample.volts[0] = 0.25;
  r.sample.volts[1] = -2.0;
  return r;
}

TEST(IoProtocol, Crc32IsIsoHdlc) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0xCBF43926u);
}

TEST(IoProtocol, CommandBytesMatchTheDocumentedVector) {
  Command c;
  c.header.unit_id = 7;
  c.header.session_id = 0x12345678;
  c.header.seq = 42;
  c.valve_v = 1.5;
  c.flags = kCmdEnable;
  std::uint8_t buf[kCommandBytes];
  ASSERT_EQ(encode(c, buf), kCommandBytes);
  EXPECT_EQ(bytes(buf, sizeof buf),
            from_hex("534b494f0100030007000000785634122a00000000000000000000000000f83f0100000000"
                     "000000980e102d"));
}

TEST(IoProtocol, HelloAndReadingBytesMatchTheDocumentedVectors) {
  Hello h;
  h.header.session_id = 0x12345678;
  h.cycle_period_ns = 100000;
  h.channel_count = 8;
  h.mode = SessionMode::kRealtime;
  std::uint8_t hb[kHelloBytes];
  ASSERT_EQ(encode(h, hb), kHelloBytes);
  EXPECT_EQ(bytes(hb, sizeof hb),
            from_hex("534b494f0100010000000000785634120000000000000000a08601000800010004f4857f"));

  std::uint8_t rb[kMaxDatagramBytes];
  const std::size_t n = encode(sample_reading(), rb);
  ASSERT_EQ(n, reading_bytes(2));
  EXPECT_EQ(bytes(rb, n),
            from_hex("534b494f0100040007000000785634122a000000000000002b00000000000000020402000000"
                     "0000000000000000f83f000000000000d03f00000000000000c0fda6fde9"));
}

TEST(IoProtocol, EveryMessageRoundTrips) {
  std::uint8_t buf[kMaxDatagramBytes];
  {
    Hello h;
    h.header.unit_id = 3;
    h.header.session_id = 99;
    h.cycle_period_ns = 100000;
    h.channel_count = 32;
    h.mode = SessionMode::kLockstep;
    h.flags = kHelloResetPlant;
    const std::size_t n = encode(h, buf);
    Hello g;
    ASSERT_EQ(decode({buf, n}, g), DecodeError::kNone);
    EXPECT_EQ(g.header.unit_id, 3u);
    EXPECT_EQ(g.header.session_id, 99u);
    EXPECT_EQ(g.channel_count, 32);
    EXPECT_EQ(g.mode, SessionMode::kLockstep);
    EXPECT_EQ(g.flags, kHelloResetPlant);
  }
  {
    HelloAck a;
    a.header.unit_id = 5;
    a.header.session_id = 99;
    a.channel_count = 8;
    a.capabilities = kCapRealtime | kCapLockstep;
    a.cycle_period_ns = 100000;
    a.watchdog_us = 5000;
    a.ramp_us = 100000;
    a.valve_limit_v = 10.0;
    a.sample.channel_count = 8;
    a.sample.state = UnitState::kReady;
    for (int i = 0; i < 8; ++i) a.sample.volts[i] = 0.1 * i - 0.3;
    const std::size_t n = encode(a, buf);
    ASSERT_EQ(n, hello_ack_bytes(8));
    HelloAck g;
    ASSERT_EQ(decode({buf, n}, g), DecodeError::kNone);
    EXPECT_EQ(g.watchdog_us, 5000u);
    EXPECT_EQ(g.ramp_us, 100000u);
    EXPECT_EQ(g.valve_limit_v, 10.0);
    EXPECT_EQ(g.sample.state, UnitState::kReady);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(g.sample.volts[i], a.sample.volts[i]);
  }
  {
    // Doubles travel bit for bit, including signed zero, subnormals and NaN payloads.
    Reading r = sample_reading();
    r.sample.channel_count = 4;
    r.sample.volts[0] = -0.0;
    r.sample.volts[1] = 4.9e-324;
    r.sample.volts[2] = std::nan("0x5");
    r.sample.volts[3] = 1e308;
    r.sample.over_range = 0x5;
    const std::size_t n = encode(r, buf);
    Reading g;
    ASSERT_EQ(decode({buf, n}, g), DecodeError::kNone);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(g.sample.volts[i]),
                std::bit_cast<std::uint64_t>(r.sample.volts[i]));
    }
    EXPECT_EQ(g.sample.over_range, 0x5u);
    EXPECT_EQ(g.header.seq, 42u);
    EXPECT_EQ(g.sample.tick, 43u);
  }
}

TEST(IoProtocol, EveryTruncationAndEveryBitFlipIsRefused) {
  std::uint8_t buf[kMaxDatagramBytes];
  const std::size_t n = encode(sample_reading(), buf);
  Reading r;
  for (std::size_t len = 0; len < n; ++len) {
    EXPECT_NE(decode({buf, len}, r), DecodeError::kNone) << "length " << len;
  }
  // CRC-32 detects every single-bit error (and every burst up to 32 bits).
  for (std::size_t bit = 0; bit < 8 * n; ++bit) {
    std::vector<std::uint8_t> d(buf, buf + n);
    d[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kBadCrc) << "bit " << bit;
  }
}

TEST(IoProtocol, SealedDamageIsNamed) {
  std::uint8_t buf[kMaxDatagramBytes];
  const std::size_t n = encode(sample_reading(), buf);
  const std::vector<std::uint8_t> good(buf, buf + n);
  Reading r;
  Envelope env;

  auto d = good;
  d[0] = 'X';
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kBadMagic);

  d = good;
  d[4] = 2;  // version 2
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kVersion);
  EXPECT_EQ(decode_envelope({d.data(), d.size()}, env), DecodeError::kVersion);
  EXPECT_EQ(env.version, 2);

  d = good;
  d[6] = 9;  // type 9
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kUnknownType);
  Command c;
  EXPECT_EQ(decode({good.data(), good.size()}, c), DecodeError::kWrongType);

  d = good;
  d[kHeaderBytes + 8] = 7;  // unit state 7
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kBadField);

  d = good;
  d[kHeaderBytes + 10] = 3;  // three channels announced, two on the wire
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kBadLength);

  d = good;
  d[kHeaderBytes + 10] = 33;  // beyond kMaxChannels
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kBadField);

  d = good;
  d.insert(d.end() - 4, 0);  // one byte too many
  reseal(d);
  EXPECT_EQ(decode({d.data(), d.size()}, r), DecodeError::kBadLength);
}

TEST(IoProtocol, AckChannelsMustMatchItsResult) {
  HelloAck a;
  a.channel_count = 8;
  a.result = HelloResult::kAccepted;
  a.sample.channel_count = 2;  // an accepted session must carry all 8
  std::uint8_t buf[kMaxDatagramBytes];
  const std::size_t n = encode(a, buf);
  HelloAck g;
  EXPECT_EQ(decode({buf, n}, g), DecodeError::kBadField);
  a.result = HelloResult::kBusy;
  a.sample.channel_count = 0;
  const std::size_t m = encode(a, buf);
  ASSERT_EQ(decode({buf, m}, g), DecodeError::kNone);
  EXPECT_EQ(g.result, HelloResult::kBusy);
}

TEST(IoProtocol, EncodeRefusesWhatItCannotWrite) {
  std::uint8_t small[10];
  EXPECT_EQ(encode(Command{}, small), 0u);
  Reading r = sample_reading();
  r.sample.channel_count = 33;
  std::uint8_t buf[kMaxDatagramBytes + 8];
  EXPECT_EQ(encode(r, buf), 0u);
  Hello h;
  h.channel_count = 0;
  const std::size_t n = encode(h, buf);
  Hello g;
  EXPECT_EQ(decode({buf, n}, g), DecodeError::kBadField);  // a session of no channels
}

}  // namespace
}  // namespace shakelab::io::proto

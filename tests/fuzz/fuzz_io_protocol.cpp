// libFuzzer target: the I/O-unit protocol (engine/io/io_protocol) and the emulator's handling of
// untrusted datagrams (engine/io/io_unit). Every input must be refused with a DecodeError or
// decode to a message that encodes and decodes back to itself; fed to a unit, it must never
// crash it, and whatever the unit answers must itself be a valid datagram. Seeds in
// corpus/io_protocol/ are one valid datagram of each type.
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "engine/io/io_protocol.hpp"
#include "engine/io/io_unit.hpp"
#include "fuzz_support.hpp"

using namespace shakelab::io;

namespace {

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

template <typename M>
void round_trip(std::span<const std::uint8_t> in) {
  M m;
  if (proto::decode(in, m) != proto::DecodeError::kNone) return;
  std::uint8_t out[proto::kMaxDatagramBytes];
  const std::size_t n = proto::encode(m, out);
  FUZZ_CHECK(n == in.size());  // exact sizes: a decoded message re-encodes to its size
  M back;
  FUZZ_CHECK(proto::decode({out, n}, back) == proto::DecodeError::kNone);
  FUZZ_CHECK(back.header.seq == m.header.seq && back.header.session_id == m.header.session_id);
  if constexpr (std::is_same_v<M, proto::Reading>) {
    FUZZ_CHECK(back.sample.channel_count == m.sample.channel_count);
    for (std::size_t i = 0; i < m.sample.channel_count; ++i)
      FUZZ_CHECK(same_bits(back.sample.volts[i], m.sample.volts[i]));
  }
  if constexpr (std::is_same_v<M, proto::Command>) FUZZ_CHECK(same_bits(back.valve_v, m.valve_v));
}

IoUnit& unit() {
  static IoUnit u = [] {
    IoUnitConfig c;
    c.channels = ChannelMap::from_sensors(c.plant.sensors);
    return IoUnit(c);
  }();
  return u;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);
  proto::Envelope env;
  (void)proto::decode_envelope(in, env);
  round_trip<proto::Hello>(in);
  round_trip<proto::HelloAck>(in);
  round_trip<proto::Command>(in);
  round_trip<proto::Reading>(in);

  // The unit: a fixed peer and a clock that moves on with the input, so sessions, commands,
  // watchdog trips and own-clock steps all happen.
  static std::int64_t now = 1'000'000'000;
  static const Endpoint peer = Endpoint::parse("127.0.0.1:40000");
  now += size > 0 ? (data[0] % 16) * 1'000'000 : 100'000;
  IoUnit& u = unit();
  u.on_time(now);
  std::uint8_t reply[proto::kMaxDatagramBytes];
  const std::size_t n = u.on_datagram(in, peer, now, reply);
  if (n > 0) {
    proto::Envelope e;
    FUZZ_CHECK(proto::decode_envelope({reply, n}, e) == proto::DecodeError::kNone);
    proto::Reading r;
    proto::HelloAck a;
    FUZZ_CHECK(proto::decode({reply, n}, r) == proto::DecodeError::kNone ||
               proto::decode({reply, n}, a) == proto::DecodeError::kNone);
  }
  UnitEvent ev;
  while (u.pop_event(ev)) {
  }
  return 0;
}

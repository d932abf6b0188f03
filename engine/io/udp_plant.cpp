#include "engine/io/udp_plant.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "engine/io/io_enum_tables.hpp"

namespace shakelab::io {
namespace {

// Single writer: a relaxed load + store is enough and cheaper than a read-modify-write.
inline void bump(std::atomic<std::uint64_t>& c, std::uint64_t by = 1) noexcept {
  c.store(c.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
}

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

constexpr std::int64_t kHelloRetryNs = 50'000'000;
constexpr std::int64_t kLockstepSpinNs = 30'000;  // spin this long before sleeping in poll
constexpr std::int64_t kReplySpinNs = 50'000;     // realtime: the same, within the deadline

std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

const char* to_string(LinkFault f) noexcept { return enum_name(f); }

void UdpPlantConfig::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("plant.udp: " + what); };
  (void)Endpoint::parse(unit);
  (void)Endpoint::parse(local);
  channels.validate();
  if (!(std::isfinite(dt_s) && dt_s > 0.0 && dt_s * 1e9 < 4e9)) bad("dt_s must be in (0, 4 s)");
  if (std::abs(dt_s * 1e9 - std::round(dt_s * 1e9)) > 1e-6) bad("dt_s must be whole nanoseconds");
  if (!(std::isfinite(valve_limit_v) && valve_limit_v > 0.0)) bad("valve_limit_v must be > 0");
  if (max_missed < 1) bad("max_missed = " + std::to_string(max_missed) + " must be >= 1");
  if (!(reply_timeout_s > 0.0 && reply_timeout_s <= dt_s)) {
    bad("reply_timeout_us must be > 0 and at most one period");
  }
  if (!(retransmit_s > 0.0 && lockstep_timeout_s >= retransmit_s)) {
    bad("lockstep: retransmit_ms must be > 0 and at most lockstep_timeout_ms");
  }
  if (!(handshake_timeout_s > 0.0)) bad("handshake_timeout_ms must be > 0");
}

UdpPlant::UdpPlant(const UdpPlantConfig& config)
    : cfg_(config), sock_(Endpoint::parse(config.local)) {
  cfg_.validate();
  sock_.connect(Endpoint::parse(cfg_.unit));
  period_ns_ = static_cast<std::uint32_t>(std::llround(cfg_.dt_s * 1e9));
  // No session yet: every field NaN, so nothing can run on a table never heard from.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  meas_ = Measurements{0.0, nan, nan, nan, nan, nan, nan, nan, nan, 0.0, 0, true};
  io_fault_ = true;
  fig_.fault.store(static_cast<std::uint8_t>(LinkFault::kNotConnected));
}

UdpPlant::~UdpPlant() { close(); }

void UdpPlant::connect() { handshake(cfg_.mode == proto::SessionMode::kLockstep); }

void UdpPlant::handshake(bool reset_plant) {
  connected_ = false;
  fig_.connected.store(false);
  std::random_device rd;
  std::uint32_t id = 0;
  while (id == 0 || id == session_id_) id = rd();
  proto::Hello h;
  h.header.unit_id = cfg_.unit_id;
  h.header.session_id = id;
  h.cycle_period_ns = period_ns_;
  h.channel_count = static_cast<std::uint16_t>(cfg_.channels.size());
  h.mode = cfg_.mode;
  h.flags = reset_plant ? proto::kHelloResetPlant : 0;
  std::uint8_t hello[proto::kHelloBytes];
  const std::size_t len = proto::encode(h, hello);

  const std::string where = "the I/O unit at " + cfg_.unit;
  sock_.drain();  // readings of an earlier session
  const std::int64_t deadline = monotonic_ns() + to_ns(cfg_.handshake_timeout_s);
  std::int64_t next_send = 0;
  for (std::int64_t now = monotonic_ns(); now < deadline; now = monotonic_ns()) {
    if (now >= next_send) {
      if (!sock_.send({hello, len})) bump(fig_.send_errors);
      next_send = now + kHelloRetryNs;
    }
    (void)sock_.wait_readable(std::min(next_send, deadline) - now);
    for (long n; (n = sock_.receive(rx_)) >= 0;) {
      const std::span<const std::uint8_t> dg(rx_, std::min<std::size_t>(n, sizeof rx_));
      proto::Envelope env;
      const proto::DecodeError e = proto::decode_envelope(dg, env);
      if (e == proto::DecodeError::kVersion) {
        std::ostringstream os;
        os << where << " speaks protocol version " << env.version
           << "; this controller speaks version " << proto::kVersion << ": refused before motion";
        throw HandshakeError(os.str());
      }
      proto::HelloAck ack;
      const proto::DecodeError de = e == proto::DecodeError::kNone ? proto::decode(dg, ack) : e;
      if (de == proto::DecodeError::kWrongType) {
        bump(fig_.rejected);
        continue;
      }
      if (de != proto::DecodeError::kNone || static_cast<std::size_t>(n) > sizeof rx_) {
        bump(fig_.corrupt);
        continue;
      }
      if (ack.header.session_id != id) {
        bump(fig_.rejected);
        continue;
      }
      std::ostringstream os;
      os << where << " (unit id " << ack.header.unit_id << ") ";
      if (ack.result != proto::HelloResult::kAccepted) {
        os << "refused the session: " << proto::to_string(ack.result) << " (it has "
           << ack.channel_count << " channels at " << ack.cycle_period_ns << " ns; asked for "
           << h.channel_count << " at " << period_ns_ << " ns)";
        throw HandshakeError(os.str());
      }
      const std::uint32_t need =
          cfg_.mode == proto::SessionMode::kLockstep ? proto::kCapLockstep : proto::kCapRealtime;
      if (ack.channel_count != h.channel_count || ack.cycle_period_ns != period_ns_ ||
          (cfg_.unit_id != 0 && ack.header.unit_id != cfg_.unit_id) ||
          (ack.capabilities & need) == 0 || ack.sample.state != proto::UnitState::kReady) {
        os << "accepted a session it cannot serve: " << ack.channel_count << " channels (want "
           << h.channel_count << "), period " << ack.cycle_period_ns << " ns (want " << period_ns_
           << "), capabilities " << ack.capabilities << ", state "
           << proto::to_string(ack.sample.state);
        throw HandshakeError(os.str());
      }
      ack_ = ack;
      session_id_ = id;
      seq_ = 1;
      answered_seq_ = 0;
      answered_mask_ = 0;
      streak_ = 0;
      connected_ = true;
      io_fault_ = false;
      fig_.connected.store(true);
      fig_.session_id.store(id);
      fig_.unit_id.store(ack.header.unit_id);
      fig_.fault.store(static_cast<std::uint8_t>(LinkFault::kNone));
      bump(fig_.handshakes);
      apply_sample(ack.sample);
      return;
    }
  }
  throw HandshakeError(where + " did not answer the handshake within " +
                       std::to_string(cfg_.handshake_timeout_s) + " s");
}

void UdpPlant::close() noexcept {
  if (!connected_) return;
  // Three copies: a lost stop only costs the unit its watchdog time.
  for (int i = 0; i < 3; ++i) (void)send_command(seq_, proto::kCmdStop);
  ++seq_;
  connected_ = false;
  fig_.connected.store(false);
}

void UdpPlant::reset() {
  // Every job opens its own session: its cycles count from 1, the unit's counters and a
  // latched watchdog start afresh, and in lockstep the emulated table is back at rest.
  handshake(cfg_.mode == proto::SessionMode::kLockstep);
  cycles_ = 0;
  meas_.t_s = 0.0;
  cmd_v_ = 0.0;
}

void UdpPlant::write(double valve_v) noexcept {
  cmd_v_ =
      std::isfinite(valve_v) ? std::clamp(valve_v, -cfg_.valve_limit_v, cfg_.valve_limit_v) : 0.0;
}

bool UdpPlant::send_command(std::uint64_t k, std::uint32_t flags) noexcept {
  proto::Command c;
  c.header.unit_id = ack_.header.unit_id;
  c.header.session_id = session_id_;
  c.header.seq = k;
  c.valve_v = cmd_v_;
  c.flags = flags;
  const std::size_t n = proto::encode(c, tx_);
  const bool ok = sock_.send({tx_, n});
  if (!ok) bump(fig_.send_errors);
  return ok;
}

void UdpPlant::advance() noexcept {
  const std::uint64_t k = seq_++;
  ++cycles_;
  bump(fig_.cycles);
  bool fresh = false;
  if (connected_) {
    const std::int64_t t_send = monotonic_ns();
    sent_ns_[k % 64] = t_send;
    (void)send_command(k, proto::kCmdEnable);
    fresh = wait_reply(k, t_send);
    if (!fresh && cfg_.mode == proto::SessionMode::kLockstep) set_fault(LinkFault::kLinkLost);
  } else {
    set_fault(LinkFault::kNotConnected);
  }
  if (fresh) {
    bump(fig_.fresh);
  } else {
    mark_missed();
  }
  // Time from the cycle count, as the simulator keeps it: identical in lockstep.
  meas_.t_s = static_cast<double>(cycles_) * cfg_.dt_s;
}

bool UdpPlant::wait_reply(std::uint64_t k, std::int64_t t_send) noexcept {
  const bool lockstep = cfg_.mode == proto::SessionMode::kLockstep && !io_fault_;
  if (!lockstep) {
    // Realtime (and a lockstep link already lost): busy-poll for the usual round trip, then
    // sleep in the kernel until the datagram or the reply deadline. Spinning all the way would
    // keep a real-time thread on the CPU for most of every period whenever the unit is slow,
    // and the kernel's real-time throttling then stops it for tens of milliseconds. A link
    // silent for 100 cycles in fault is only looked at, not waited for.
    const bool gone = io_fault_ && streak_ > 100;
    const std::int64_t deadline = gone ? t_send : t_send + to_ns(cfg_.reply_timeout_s);
    const std::int64_t spin_until = std::min(deadline, t_send + kReplySpinNs);
    for (;;) {
      const long n = sock_.receive(rx_);
      if (n >= 0) {
        if (take(n, k, t_send) == 1) return true;
        continue;
      }
      const std::int64_t now = monotonic_ns();
      if (now >= deadline) return false;
      if (now < spin_until) {
        cpu_relax();
      } else {
        (void)sock_.wait_readable(deadline - now);
      }
    }
  }
  const std::int64_t give_up = t_send + to_ns(cfg_.lockstep_timeout_s);
  const std::int64_t retransmit = to_ns(cfg_.retransmit_s);
  std::int64_t last_send = t_send;
  for (;;) {
    for (long n; (n = sock_.receive(rx_)) >= 0;) {
      if (take(n, k, t_send) == 1) return true;
    }
    const std::int64_t now = monotonic_ns();
    if (now >= give_up) return false;
    if (now >= last_send + retransmit) {
      (void)send_command(k, proto::kCmdEnable);
      bump(fig_.retransmits);
      last_send = now;
    }
    if (now < t_send + kLockstepSpinNs) {
      cpu_relax();
      continue;
    }
    (void)sock_.wait_readable(std::min(last_send + retransmit, give_up) - now);
  }
}

int UdpPlant::take(long n, std::uint64_t k, std::int64_t t_send) noexcept {
  if (static_cast<std::size_t>(n) > sizeof rx_) {  // truncated: larger than any valid datagram
    bump(fig_.corrupt);
    return 0;
  }
  const proto::DecodeError e =
      proto::decode(std::span<const std::uint8_t>(rx_, static_cast<std::size_t>(n)), reading_);
  if (e != proto::DecodeError::kNone) {
    bump(e == proto::DecodeError::kWrongType ? fig_.rejected : fig_.corrupt);
    return 0;
  }
  const proto::Header& h = reading_.header;
  if (h.session_id != session_id_ || h.unit_id != ack_.header.unit_id || h.seq > k ||
      reading_.sample.channel_count != cfg_.channels.size()) {
    bump(fig_.rejected);
    return 0;
  }
  // A 64-cycle window of the cycles answered tells a duplicate from a late first answer.
  if (h.seq > answered_seq_) {
    const std::uint64_t shift = h.seq - answered_seq_;
    answered_mask_ = shift >= 64 ? 1u : (answered_mask_ << shift) | 1u;
    answered_seq_ = h.seq;
  } else {
    const std::uint64_t d = answered_seq_ - h.seq;
    if (d < 64 && ((answered_mask_ >> d) & 1u) != 0) {
      bump(fig_.duplicate);
      return 0;
    }
    if (d < 64) answered_mask_ |= std::uint64_t{1} << d;
  }
  if (h.seq < k) {
    bump(fig_.late);
    if (k - h.seq < 64)
      rtt_.record(static_cast<double>(monotonic_ns() - sent_ns_[h.seq % 64]) * 1e-9);
    return 0;
  }
  rtt_.record(static_cast<double>(monotonic_ns() - t_send) * 1e-9);
  apply_sample(reading_.sample);
  return 1;
}

void UdpPlant::apply_sample(const proto::Sample& s) noexcept {
  Measurements m = meas_;
  const ConversionFlags f = cfg_.channels.to_si(s.volts.data(), s.over_range, m);
  if (f.over_range != 0)
    bump(fig_.over_range, static_cast<std::uint64_t>(std::popcount(f.over_range)));
  m.valve_cmd_v = s.valve_out_v;
  m.stale_cycles = 0;
  streak_ = 0;
  fig_.unit_state.store(static_cast<std::uint8_t>(s.state), std::memory_order_relaxed);
  fig_.unit_status.store(s.status, std::memory_order_relaxed);
  meas_ = m;
  // After the handshake the unit is ready; from the first command on it must be active.
  if (s.state != proto::UnitState::kActive && s.state != proto::UnitState::kReady) {
    set_fault(LinkFault::kUnitState);
  }
  meas_.io_fault = io_fault_;
}

void UdpPlant::mark_missed() noexcept {
  bump(fig_.missed);
  ++streak_;
  if (streak_ > fig_.longest_burst.load(std::memory_order_relaxed)) {
    fig_.longest_burst.store(streak_, std::memory_order_relaxed);
  }
  if (streak_ >= static_cast<std::uint32_t>(cfg_.max_missed)) set_fault(LinkFault::kMissed);
  meas_.stale_cycles = streak_;
  if (io_fault_) {
    // In fault, a stop must act on fresh readings only: old values are not handed out again.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (double* f : {&meas_.x_m, &meas_.a_m_s2, &meas_.spool_m, &meas_.p1_pa, &meas_.p2_pa,
                      &meas_.ps_pa, &meas_.pr_pa, &meas_.load_cell_n, &meas_.valve_cmd_v}) {
      *f = nan;
    }
  }
  meas_.io_fault = io_fault_;
}

void UdpPlant::set_fault(LinkFault f) noexcept {
  if (!io_fault_) {
    io_fault_ = true;
    bump(fig_.faults);
    fig_.fault.store(static_cast<std::uint8_t>(f), std::memory_order_relaxed);
  }
  meas_.io_fault = true;
}

LinkFigures UdpPlant::link_figures() const noexcept {
  LinkFigures l;
  auto ld = [](const auto& a) { return a.load(std::memory_order_relaxed); };
  l.connected = ld(fig_.connected);
  l.lockstep = cfg_.mode == proto::SessionMode::kLockstep;
  l.unit_id = ld(fig_.unit_id);
  l.session_id = ld(fig_.session_id);
  l.unit_state = ld(fig_.unit_state);
  l.unit_status = ld(fig_.unit_status);
  l.handshakes = ld(fig_.handshakes);
  l.cycles = ld(fig_.cycles);
  l.fresh = ld(fig_.fresh);
  l.missed = ld(fig_.missed);
  l.late = ld(fig_.late);
  l.duplicate = ld(fig_.duplicate);
  l.corrupt = ld(fig_.corrupt);
  l.rejected = ld(fig_.rejected);
  l.retransmits = ld(fig_.retransmits);
  l.send_errors = ld(fig_.send_errors);
  l.over_range = ld(fig_.over_range);
  l.longest_missed_burst = ld(fig_.longest_burst);
  l.faults = ld(fig_.faults);
  l.fault = static_cast<LinkFault>(ld(fig_.fault));
  l.rtt = rtt_.summary();
  return l;
}

}  // namespace shakelab::io

#include "engine/io/io_unit.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/io/io_enum_tables.hpp"

namespace shakelab::io {
namespace {

constexpr std::uint64_t kMaxCatchUpCycles = 100;   // beyond this the watchdog had tripped
constexpr std::uint64_t kMaxStepsPerCall = 10000;  // 1 s of own clock per on_time()
constexpr std::int64_t kIdlePollNs = 50'000'000;   // the process loop checks its stop flag

bool same_peer(const Endpoint& a, const Endpoint& b) noexcept {
  return a.addr.sin_addr.s_addr == b.addr.sin_addr.s_addr && a.addr.sin_port == b.addr.sin_port;
}

std::int64_t ns(double s) noexcept { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

const char* to_string(UnitEventType t) noexcept { return enum_name(t); }

void IoUnitConfig::validate() const {
  auto positive = [](const char* what, double v) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string("io_unit: ") + what + " must be finite and > 0");
    }
  };
  positive("watchdog_ms", watchdog_s);
  positive("ramp_ms", ramp_s);
  positive("lockstep_timeout_ms", lockstep_timeout_s);
  positive("rest_velocity_m_s", rest_velocity_m_s);
  positive("rest_hold_s", rest_hold_s);
  channels.validate();
  if (channels.size() > proto::kMaxChannels)
    throw std::invalid_argument("io_unit: too many channels");
}

IoUnit::IoUnit(const IoUnitConfig& config) : cfg_(config), plant_(config.plant, config.noise) {
  cfg_.validate();
  const double dt = plant_.dt_s();
  period_ns_ = static_cast<std::uint32_t>(std::llround(dt * 1e9));
  ramp_cycles_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(cfg_.ramp_s / dt)));
  rest_cycles_needed_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(cfg_.rest_hold_s / dt)));
  contact_m_ = plant_.model().contact_start_m;
}

double IoUnit::ramp_value(std::uint64_t k) const noexcept {
  if (k >= ramp_cycles_) return 0.0;
  return ramp_from_v_ * 0.5 *
         (1.0 +
          std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(ramp_cycles_)));
}

void IoUnit::step(double valve_v) noexcept {
  plant_.write(valve_v);
  plant_.advance();
  out_v_ = plant_.read().valve_cmd_v;
  ++tick_;
  if (stepping_) max_abs_x_ = std::max(max_abs_x_, std::abs(plant_.true_state().x_m[0]));
}

UnitEvent& IoUnit::emit(UnitEventType type, std::int64_t now) noexcept {
  UnitEvent e;
  e.type = type;
  e.wall_ns = now;
  e.since_last_command_s = static_cast<double>(now - last_cmd_ns_) * 1e-9;
  e.plant_t_s = static_cast<double>(tick_) * plant_.dt_s();
  e.x_m = plant_.true_state().x_m[0];
  e.v_m_s = plant_.true_state().v_m_s[0];
  e.valve_v = out_v_;
  e.max_abs_x_m = max_abs_x_;
  e.end_stop_contact_m = contact_m_;
  e.session_id = session_id_;
  e.mode = mode_;
  if (ev_count_ == kEventCapacity) {  // the oldest goes: the latest state matters most
    ev_head_ = (ev_head_ + 1) % kEventCapacity;
    --ev_count_;
  }
  UnitEvent& slot = events_[(ev_head_ + ev_count_) % kEventCapacity];
  slot = e;
  ++ev_count_;
  return slot;
}

bool IoUnit::pop_event(UnitEvent& e) noexcept {
  if (ev_count_ == 0) return false;
  e = events_[ev_head_];
  ev_head_ = (ev_head_ + 1) % kEventCapacity;
  --ev_count_;
  return true;
}

void IoUnit::fill_sample(proto::Sample& s) const noexcept {
  const ConversionFlags f = cfg_.channels.to_volts(plant_.read(), s.volts.data());
  s.tick = tick_;
  s.state = state_;
  s.status = static_cast<std::uint8_t>((watchdog_tripped_ ? proto::kStatusWatchdogTripped : 0) |
                                       (stop_requested_ ? proto::kStatusStopRequested : 0) |
                                       (enabled_ ? proto::kStatusEnabled : 0) |
                                       (gap_flag_ ? proto::kStatusCommandGap : 0));
  s.channel_count = static_cast<std::uint16_t>(cfg_.channels.size());
  s.over_range = f.over_range;
  s.valve_out_v = out_v_;
}

std::size_t IoUnit::encode_reading(std::uint64_t seq, std::span<std::uint8_t> reply) noexcept {
  proto::Reading r;
  r.header.unit_id = cfg_.unit_id;
  r.header.session_id = session_id_;
  r.header.seq = seq;
  fill_sample(r.sample);
  return proto::encode(r, reply);
}

std::size_t IoUnit::on_datagram(std::span<const std::uint8_t> in, const Endpoint& from,
                                std::int64_t now, std::span<std::uint8_t> reply) noexcept {
  proto::Envelope env;
  const proto::DecodeError e = proto::decode_envelope(in, env);
  if (e == proto::DecodeError::kVersion &&
      env.type == static_cast<std::uint16_t>(proto::MessageType::kHello)) {
    // A controller of another version: answer in ours, so that it can say what it met.
    proto::Hello h;
    h.header.session_id = 0;
    ++counters_.rejected;
    return answer_hello(h, proto::HelloResult::kVersionMismatch, now, reply);
  }
  if (e != proto::DecodeError::kNone) {
    ++counters_.corrupt;
    return 0;
  }
  if (env.type == static_cast<std::uint16_t>(proto::MessageType::kHello)) {
    proto::Hello h;
    if (proto::decode(in, h) != proto::DecodeError::kNone) {
      ++counters_.corrupt;
      return 0;
    }
    return on_hello(h, from, now, reply);
  }
  if (env.type == static_cast<std::uint16_t>(proto::MessageType::kCommand)) {
    proto::Command c;
    if (proto::decode(in, c) != proto::DecodeError::kNone) {
      ++counters_.corrupt;
      return 0;
    }
    return on_command(c, from, now, reply);
  }
  ++counters_.rejected;  // a unit never takes readings or acks
  return 0;
}

std::size_t IoUnit::answer_hello(const proto::Hello& h, proto::HelloResult why, std::int64_t now,
                                 std::span<std::uint8_t> reply) noexcept {
  proto::HelloAck a;
  a.header.unit_id = cfg_.unit_id;
  a.header.session_id = h.header.session_id;
  a.result = why;
  a.channel_count = static_cast<std::uint16_t>(cfg_.channels.size());
  a.capabilities = cfg_.capabilities;
  a.cycle_period_ns = period_ns_;
  a.watchdog_us = static_cast<std::uint32_t>(std::llround(cfg_.watchdog_s * 1e6));
  a.ramp_us = static_cast<std::uint32_t>(std::llround(cfg_.ramp_s * 1e6));
  a.valve_limit_v = plant_.model().valve_limit_v;
  if (why == proto::HelloResult::kAccepted) {
    fill_sample(a.sample);
  } else {
    a.sample.state = state_;
    a.sample.channel_count = 0;
    emit(UnitEventType::kSessionRefused, now).result = why;
  }
  return proto::encode(a, reply);
}

std::size_t IoUnit::on_hello(const proto::Hello& h, const Endpoint& from, std::int64_t now,
                             std::span<std::uint8_t> reply) noexcept {
  using R = proto::HelloResult;
  if (h.header.unit_id != 0 && h.header.unit_id != cfg_.unit_id)
    return answer_hello(h, R::kUnitIdMismatch, now, reply);
  if (h.channel_count != cfg_.channels.size())
    return answer_hello(h, R::kChannelMismatch, now, reply);
  if (h.cycle_period_ns != period_ns_) return answer_hello(h, R::kPeriodMismatch, now, reply);
  const std::uint32_t need =
      h.mode == proto::SessionMode::kLockstep ? proto::kCapLockstep : proto::kCapRealtime;
  if ((cfg_.capabilities & need) == 0) return answer_hello(h, R::kModeUnsupported, now, reply);
  const bool open = state_ != proto::UnitState::kIdle;
  if (open && h.header.session_id == session_id_ && same_peer(from, peer_)) {
    // The same HELLO again (its ACK was lost): answer again, change nothing.
    return answer_hello(h, R::kAccepted, now, reply);
  }
  const bool live = state_ == proto::UnitState::kActive || state_ == proto::UnitState::kReady;
  if ((live && !same_peer(from, peer_)) || state_ == proto::UnitState::kRampDown) {
    return answer_hello(h, R::kBusy, now, reply);
  }
  session_id_ = h.header.session_id;
  peer_ = from;
  mode_ = h.mode;
  last_seq_ = 0;
  tick_ = 0;
  last_reply_len_ = 0;
  watchdog_tripped_ = stop_requested_ = enabled_ = gap_flag_ = stepping_ = false;
  ramp_k_ = 0;
  if ((h.flags & proto::kHelloResetPlant) != 0 && (cfg_.capabilities & proto::kCapEmulator) != 0) {
    // As the in-process simulator starts each job: reset, then its noise seeded again.
    plant_.reset();
    plant_.set_noise(cfg_.noise);
  }
  // Until the first command the output is at null (an accepted HELLO during a session drops
  // the valve at once: controllers open a session only with the valve at null).
  plant_.write(0.0);
  out_v_ = 0.0;
  state_ = proto::UnitState::kReady;
  last_cmd_ns_ = now;
  emit(UnitEventType::kSessionOpened, now);
  return answer_hello(h, R::kAccepted, now, reply);
}

std::size_t IoUnit::on_command(const proto::Command& c, const Endpoint& from, std::int64_t now,
                               std::span<std::uint8_t> reply) noexcept {
  if (state_ == proto::UnitState::kIdle || c.header.session_id != session_id_ ||
      !same_peer(from, peer_) || (c.header.unit_id != 0 && c.header.unit_id != cfg_.unit_id)) {
    ++counters_.rejected;
    return 0;
  }
  if (!std::isfinite(c.valve_v)) {  // not a valid command: it does not feed the watchdog
    ++counters_.corrupt;
    return 0;
  }
  if (state_ == proto::UnitState::kRampDown || state_ == proto::UnitState::kSafeHold) {
    // Latched: say so on every command, obey none.
    return encode_reading(c.header.seq, reply);
  }
  const std::uint64_t seq = c.header.seq;
  if (seq == last_seq_ && last_reply_len_ > 0) {
    ++counters_.duplicates;
    const std::size_t n = std::min(last_reply_len_, reply.size());
    std::memcpy(reply.data(), last_reply_, n);
    return n;
  }
  if (seq <= last_seq_) {
    ++counters_.stale;
    return 0;
  }
  last_cmd_ns_ = now;
  if ((c.flags & proto::kCmdStop) != 0) {
    last_seq_ = seq;
    stop_requested_ = true;
    begin_stop(UnitEventType::kStopRequested, now);
    return encode_reading(seq, reply);
  }
  const std::uint64_t gap = seq - last_seq_ - 1;
  gap_flag_ = gap > 0;
  counters_.gap_cycles += gap;
  // The periods whose commands never came passed with the previous output held.
  for (std::uint64_t i = 0; i < std::min(gap, kMaxCatchUpCycles); ++i) step(out_v_);
  enabled_ = (c.flags & proto::kCmdEnable) != 0;
  double target = c.valve_v;
  if (enabled_) {
    ramp_k_ = 0;
  } else {
    if (ramp_k_ == 0) ramp_from_v_ = out_v_;
    target = ramp_value(ramp_k_);
    ramp_k_ = std::min(ramp_k_ + 1, ramp_cycles_);
  }
  state_ = proto::UnitState::kActive;
  step(target);
  last_seq_ = seq;
  ++counters_.commands;
  last_reply_len_ = encode_reading(seq, {last_reply_, sizeof last_reply_});
  const std::size_t n = std::min(last_reply_len_, reply.size());
  std::memcpy(reply.data(), last_reply_, n);
  return n;
}

void IoUnit::begin_stop(UnitEventType why, std::int64_t now) noexcept {
  state_ = proto::UnitState::kRampDown;
  stepping_ = true;
  own_t0_ns_ = now;
  own_steps_ = 0;
  ramp_from_v_ = out_v_;
  rest_count_ = 0;
  max_abs_x_ = std::abs(plant_.true_state().x_m[0]);
  emit(why, now);
}

void IoUnit::on_time(std::int64_t now) noexcept {
  if (state_ == proto::UnitState::kActive) {
    const bool realtime = mode_ == proto::SessionMode::kRealtime;
    if (now - last_cmd_ns_ > ns(realtime ? cfg_.watchdog_s : cfg_.lockstep_timeout_s)) {
      // The same safe state either way; a lockstep controller between jobs is merely idle.
      watchdog_tripped_ = true;
      begin_stop(realtime ? UnitEventType::kWatchdogTripped : UnitEventType::kLockstepTimeout, now);
    }
  }
  if (!stepping_ || now < own_t0_ns_) return;
  const auto due = static_cast<std::uint64_t>((now - own_t0_ns_) / period_ns_);
  const std::uint64_t end = std::min(due, own_steps_ + kMaxStepsPerCall);
  while (stepping_ && own_steps_ < end) {
    const std::uint64_t k = own_steps_++;
    step(ramp_value(k));
    const std::int64_t t_step = own_t0_ns_ + static_cast<std::int64_t>(own_steps_) * period_ns_;
    if (state_ == proto::UnitState::kRampDown && k >= ramp_cycles_) {
      state_ = proto::UnitState::kSafeHold;
      emit(UnitEventType::kValveAtZero, t_step);
    }
    if (state_ != proto::UnitState::kSafeHold) continue;
    rest_count_ =
        std::abs(plant_.true_state().v_m_s[0]) < cfg_.rest_velocity_m_s ? rest_count_ + 1 : 0;
    if (rest_count_ >= rest_cycles_needed_) {
      // At rest with the valve at null: the table is hydraulically locked; stepping ends.
      stepping_ = false;
      emit(UnitEventType::kTableAtRest, t_step);
    }
  }
}

std::int64_t IoUnit::next_deadline_ns() const noexcept {
  if (stepping_) return own_t0_ns_ + static_cast<std::int64_t>(own_steps_ + 1) * period_ns_;
  if (state_ == proto::UnitState::kActive) {
    const double limit =
        mode_ == proto::SessionMode::kRealtime ? cfg_.watchdog_s : cfg_.lockstep_timeout_s;
    return last_cmd_ns_ + ns(limit) + 1;
  }
  return std::numeric_limits<std::int64_t>::max();
}

void serve_io_unit(IoUnit& unit, UdpSocket& sock, const std::atomic<bool>& stop,
                   const std::function<void(const UnitEvent&)>& on_event) {
  std::uint8_t rx[proto::kMaxDatagramBytes + 64];
  std::uint8_t tx[proto::kMaxDatagramBytes];
  UnitEvent ev;
  while (!stop.load(std::memory_order_relaxed)) {
    std::int64_t now = monotonic_ns();
    unit.on_time(now);
    while (unit.pop_event(ev)) on_event(ev);
    const std::int64_t wait =
        std::clamp<std::int64_t>(unit.next_deadline_ns() - now, 0, kIdlePollNs);
    if (wait > 0) (void)sock.wait_readable(wait);
    Endpoint from;
    for (long n; (n = sock.receive(rx, &from)) >= 0;) {
      if (static_cast<std::size_t>(n) > sizeof rx) continue;  // oversize: not ours
      now = monotonic_ns();
      // The watchdog is judged before a late command can hide its expiry.
      unit.on_time(now);
      const std::size_t len = unit.on_datagram({rx, static_cast<std::size_t>(n)}, from, now, tx);
      if (len > 0) (void)sock.send_to({tx, len}, from);
    }
  }
  while (unit.pop_event(ev)) on_event(ev);
}

}  // namespace shakelab::io

#pragma once
// A fault injector between a controller and an I/O unit. It sits at the unit's socket, on the
// unit's own thread: each datagram from the controller may be lost or corrupted before the
// unit sees it, each answer lost, corrupted or held back before it leaves. On the wire this is
// exactly a lossy link, without the extra hop (and wake-up) a proxy process would add to
// every round trip. Rules select datagrams by their cycle number (the header's seq), so a
// burst falls on the same cycles however loaded the machine is; the random ones draw from a
// seeded generator in datagram order.
#include <poll.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "engine/io/io_protocol.hpp"
#include "engine/io/io_unit.hpp"
#include "engine/io/udp_socket.hpp"

namespace shakelab::io::testing {

enum class Dir { kToUnit, kToController, kBoth };

struct FaultRule {
  Dir dir = Dir::kBoth;
  std::uint64_t from_seq = 0;  ///< applies to cycles [from_seq, to_seq)
  std::uint64_t to_seq = std::numeric_limits<std::uint64_t>::max();
  double drop_p = 0.0;     ///< 1: every datagram
  double corrupt_p = 0.0;  ///< one byte flipped (the CRC no longer matches)
  double delay_s = 0.0;    ///< held this long before it leaves
};

struct FaultCounters {
  std::atomic<std::uint64_t> dropped{0}, corrupted{0}, delayed{0};
};

/// An IoUnit on 127.0.0.1:<free port>, served by its own thread through the fault rules.
class FaultyUnit {
 public:
  /// `rt_priority` > 0: SCHED_FIFO when permitted (a unit is its own real-time device; one
  /// above the loop's lets it answer even when both share a core).
  FaultyUnit(const IoUnitConfig& cfg, std::vector<FaultRule> rules = {}, std::uint64_t seed = 1,
             int rt_priority = 0)
      : unit_(cfg),
        sock_(Endpoint::parse("127.0.0.1:0")),
        port_(sock_.local().port()),
        rules_(std::move(rules)),
        rng_(seed) {
    held_.reserve(kMaxHeld);
    thread_ = std::thread([this] { run(); });
    if (rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = rt_priority;
      fifo_ = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &sp) == 0;
    }
  }
  ~FaultyUnit() { stop(); }
  /// The unit stops answering (as a unit that died); its state is then safe to read.
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] bool fifo() const { return fifo_; }
  /// Only after stop(), or for figures that tolerate a race.
  [[nodiscard]] const IoUnit& unit() const { return unit_; }
  [[nodiscard]] const FaultCounters& counters() const { return counters_; }

 private:
  static constexpr std::size_t kMaxHeld = 8192;
  struct Held {
    std::int64_t release_ns = 0;
    Endpoint to;
    std::size_t len = 0;
    std::uint8_t data[proto::kMaxDatagramBytes];
  };

  static std::uint64_t seq_of(const std::uint8_t* d, std::size_t n) {
    std::uint64_t s = 0;
    if (n >= proto::kHeaderBytes) {
      for (int i = 0; i < 8; ++i) s |= static_cast<std::uint64_t>(d[16 + i]) << (8 * i);
    }
    return s;
  }

  // Applies the rules to one datagram: false when it is lost; `delay` when it must wait.
  bool pass(std::uint8_t* d, std::size_t n, bool to_unit, double& delay) {
    const std::uint64_t seq = seq_of(d, n);
    delay = 0.0;
    for (const FaultRule& r : rules_) {
      const bool dir_ok = r.dir == Dir::kBoth || (r.dir == Dir::kToUnit) == to_unit;
      if (!dir_ok || seq < r.from_seq || seq >= r.to_seq) continue;
      if (r.drop_p > 0 && uni_(rng_) < r.drop_p) {
        counters_.dropped.fetch_add(1);
        return false;
      }
      if (r.corrupt_p > 0 && uni_(rng_) < r.corrupt_p && n > proto::kHeaderBytes + 4) {
        d[proto::kHeaderBytes + seq % (n - proto::kHeaderBytes - 4)] ^= 0x5A;
        counters_.corrupted.fetch_add(1);
      }
      delay = std::max(delay, r.delay_s);
    }
    return true;
  }

  void run() {
    std::uint8_t rx[proto::kMaxDatagramBytes + 64];
    std::uint8_t tx[proto::kMaxDatagramBytes];
    UnitEvent ev;
    while (!stop_.load(std::memory_order_relaxed)) {
      std::int64_t now = monotonic_ns();
      unit_.on_time(now);
      while (unit_.pop_event(ev)) {
      }
      std::int64_t next = std::min(unit_.next_deadline_ns(), now + 1'000'000);
      for (std::size_t i = 0; i < held_.size();) {
        if (held_[i].release_ns <= now) {
          (void)sock_.send_to({held_[i].data, held_[i].len}, held_[i].to);
          held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(i));
        } else {
          next = std::min(next, held_[i].release_ns);
          ++i;
        }
      }
      if (next > now) (void)sock_.wait_readable(next - now);
      Endpoint from;
      for (long n; (n = sock_.receive(rx, &from)) >= 0;) {
        if (static_cast<std::size_t>(n) > sizeof rx) continue;
        double delay = 0.0;
        if (!pass(rx, static_cast<std::size_t>(n), true, delay)) continue;
        now = monotonic_ns();
        unit_.on_time(now);
        std::size_t len = unit_.on_datagram({rx, static_cast<std::size_t>(n)}, from, now, tx);
        if (len == 0 || !pass(tx, len, false, delay)) continue;
        if (delay > 0.0 && held_.size() < kMaxHeld) {
          Held h;
          h.release_ns = now + static_cast<std::int64_t>(delay * 1e9);
          h.to = from;
          h.len = len;
          std::memcpy(h.data, tx, len);
          held_.push_back(h);
          counters_.delayed.fetch_add(1);
        } else {
          (void)sock_.send_to({tx, len}, from);
        }
      }
    }
  }

  IoUnit unit_;
  UdpSocket sock_;
  std::uint16_t port_;
  std::vector<FaultRule> rules_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  std::vector<Held> held_;
  FaultCounters counters_;
  std::atomic<bool> stop_{false};
  bool fifo_ = false;
  std::thread thread_;
};

}  // namespace shakelab::io::testing

#pragma once
/// @file A non-blocking IPv4 UDP socket (RAII) and the "HOST:PORT" endpoints the I/O link is
/// configured with. Opening, binding and connecting resolve names and may throw (not RT);
/// send, receive and wait are single system calls without allocation (RT-safe).
#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace shakelab::io {

/// An IPv4 address and port.
struct Endpoint {
  sockaddr_in addr{};
  /// "HOST:PORT" (a dotted quad or a name resolved once, here); port 0 allowed for a bind.
  /// Throws std::invalid_argument naming the text when it is not one.
  [[nodiscard]] static Endpoint parse(const std::string& host_port);
  [[nodiscard]] std::string to_string() const;
  [[nodiscard]] std::uint16_t port() const noexcept;
};

class UdpSocket {
 public:
  /// A socket bound to `local` (port 0: any free port). Throws std::system_error.
  explicit UdpSocket(const Endpoint& local);
  ~UdpSocket();
  UdpSocket(UdpSocket&& o) noexcept;
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Only datagrams from `peer` are received from now on, and send() goes there. Throws
  /// std::system_error.
  void connect(const Endpoint& peer);
  /// The address actually bound (its port when bound to 0).
  [[nodiscard]] Endpoint local() const;

  /// Sends one datagram to the connected peer; false when the kernel refused it (full
  /// buffer, unreachable peer). RT-safe.
  bool send(std::span<const std::uint8_t> data) noexcept;
  /// Sends one datagram to `to`. RT-safe.
  bool send_to(std::span<const std::uint8_t> data, const Endpoint& to) noexcept;
  /// One waiting datagram into `buf` without blocking: its size (truncated datagrams are
  /// reported at their full size, larger than buf), or -1 when none is waiting. `from`, when
  /// given, receives the sender. RT-safe.
  long receive(std::span<std::uint8_t> buf, Endpoint* from = nullptr) noexcept;
  /// Waits up to `timeout_ns` (>= 0) for a datagram; true when one is waiting. Not for the
  /// realtime path (it sleeps), fine in lockstep and in the unit.
  bool wait_readable(std::int64_t timeout_ns) noexcept;
  /// Drops every datagram waiting. RT-safe.
  void drain() noexcept;
  [[nodiscard]] int fd() const noexcept { return fd_; }

 private:
  int fd_ = -1;
};

/// CLOCK_MONOTONIC in nanoseconds.
[[nodiscard]] std::int64_t monotonic_ns() noexcept;

}  // namespace shakelab::io

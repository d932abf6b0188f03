#include "engine/io/udp_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>
#include <stdexcept>
#include <system_error>

namespace shakelab::io {
namespace {

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

}  // namespace

Endpoint Endpoint::parse(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  auto bad = [&](const char* why) {
    throw std::invalid_argument("\"" + host_port + "\" is not HOST:PORT (" + why + ")");
  };
  if (colon == std::string::npos || colon == 0) bad("missing host or port");
  const std::string host = host_port.substr(0, colon);
  const std::string port_text = host_port.substr(colon + 1);
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos) {
    bad("the port must be 0..65535");
  }
  const unsigned long port = std::stoul(port_text);
  if (port > 65535) bad("the port must be 0..65535");
  Endpoint e;
  e.addr.sin_family = AF_INET;
  e.addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &e.addr.sin_addr) == 1) return e;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) {
    bad("the host does not resolve to an IPv4 address");
  }
  e.addr.sin_addr = reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return e;
}

std::string Endpoint::to_string() const {
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &addr.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(port());
}

std::uint16_t Endpoint::port() const noexcept { return ntohs(addr.sin_port); }

UdpSocket::UdpSocket(const Endpoint& local) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw_errno("socket");
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local.addr), sizeof local.addr) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::system_error(err, std::generic_category(), "bind " + local.to_string());
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpSocket::UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

void UdpSocket::connect(const Endpoint& peer) {
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&peer.addr), sizeof peer.addr) != 0) {
    throw_errno("connect " + peer.to_string());
  }
}

Endpoint UdpSocket::local() const {
  Endpoint e;
  socklen_t len = sizeof e.addr;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&e.addr), &len) != 0)
    throw_errno("getsockname");
  return e;
}

bool UdpSocket::send(std::span<const std::uint8_t> data) noexcept {
  return ::send(fd_, data.data(), data.size(), MSG_DONTWAIT) == static_cast<ssize_t>(data.size());
}

bool UdpSocket::send_to(std::span<const std::uint8_t> data, const Endpoint& to) noexcept {
  return ::sendto(fd_, data.data(), data.size(), MSG_DONTWAIT,
                  reinterpret_cast<const sockaddr*>(&to.addr),
                  sizeof to.addr) == static_cast<ssize_t>(data.size());
}

long UdpSocket::receive(std::span<std::uint8_t> buf, Endpoint* from) noexcept {
  for (;;) {
    sockaddr_in src{};
    socklen_t len = sizeof src;
    // MSG_TRUNC: the full size comes back even when the datagram did not fit, so an
    // oversized datagram is rejected by its length instead of being parsed truncated.
    const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&src), &len);
    if (n >= 0) {
      if (from != nullptr) from->addr = src;
      return static_cast<long>(n);
    }
    // ECONNREFUSED: an ICMP "port unreachable" for an earlier send (the peer is gone);
    // it carries no datagram, so look again. EINTR: retry. Anything else: nothing waiting.
    if (errno != ECONNREFUSED && errno != EINTR) return -1;
  }
}

bool UdpSocket::wait_readable(std::int64_t timeout_ns) noexcept {
  pollfd p{fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000),
              static_cast<long>(timeout_ns % 1000000000)};
  // POLLERR (a pending ICMP error) counts as readable: receive() clears it.
  return ::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & (POLLIN | POLLERR)) != 0;
}

void UdpSocket::drain() noexcept {
  std::uint8_t scratch[64];
  while (receive(scratch) >= 0) {
  }
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace shakelab::io

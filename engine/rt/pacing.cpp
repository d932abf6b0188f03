#include "engine/rt/pacing.hpp"

#include "engine/enum_tables.hpp"

#include <cerrno>
#include <cmath>

namespace shakelab::rt {

const char* to_string(Pacing p) noexcept { return enum_name(p); }

namespace {
timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return ts;
}
}  // namespace

Pacer::Pacer(double period_s, double spin_s) noexcept
    : period_ns_(static_cast<std::int64_t>(std::llround(period_s * 1e9))),
      spin_ns_(static_cast<std::int64_t>(std::llround(spin_s * 1e9))) {
  resync();
}

std::int64_t Pacer::now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void Pacer::resync() noexcept {
  deadline_ns_ = now_ns() + period_ns_;
  streak_ = 0;
}

double Pacer::wait() noexcept {
  const std::int64_t wake_at = deadline_ns_ - spin_ns_;
  if (now_ns() < wake_at) {
    const timespec ts = to_timespec(wake_at);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  std::int64_t now = now_ns();
  while (now < deadline_ns_) now = now_ns();
  return static_cast<double>(now - deadline_ns_) * 1e-9;
}

bool Pacer::end_cycle() noexcept {
  deadline_ns_ += period_ns_;
  const std::int64_t now = now_ns();
  const bool overrun = now > deadline_ns_;
  streak_ = overrun ? streak_ + 1 : 0;
  if (now > deadline_ns_ + period_ns_) deadline_ns_ = now;  // re-base, see class comment
  return overrun;
}

}  // namespace shakelab::rt

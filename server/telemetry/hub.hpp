#pragma once
/// @file Fans loop samples out to WebSocket clients. The pump thread pushes samples in; every
/// 1/frame_rate of loop time the hub closes a frame, serialises it once per distinct client
/// rate, and offers it to each client's bounded queue. A slow client loses frames (counted and
/// reported in its next frame); it never slows the pump, the loop or the other clients.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/rt/job.hpp"
#include "server/telemetry/sample.hpp"

namespace shakelab::server::telemetry {

/// What the hub needs of a client connection.
class Client {
 public:
  virtual ~Client() = default;
  /// Decimated sample rate the client asked for, Hz.
  [[nodiscard]] virtual double rate_hz() const = 0;
  /// Queues a telemetry frame; may drop it (the client counts drops).
  virtual void offer_frame(std::shared_ptr<const std::string> frame) = 0;
  /// Queues a state or event message; never dropped.
  virtual void send_message(std::shared_ptr<const std::string> msg) = 0;
};

struct HubSettings {
  double loop_rate_hz = 10000.0;
  double frame_rate_hz = 25.0;
  double max_sample_rate_hz = 1000.0;
};

class Hub {
 public:
  explicit Hub(HubSettings s);

  void add(const std::shared_ptr<Client>& c);
  void remove(const Client* c);
  [[nodiscard]] std::size_t client_count() const;

  /// Pump thread only. `kind`/`job_id` describe the job the samples belong to (job_id 0: none).
  void push(const Sample* samples, std::size_t n, rt::JobKind kind, long long job_id);
  /// Closes the current frame early (end of a job).
  void flush();
  /// Broadcasts a state or event message (any thread).
  void broadcast(const std::string& json_text);

  /// Frames sent to clients (offered), for tests and metrics.
  [[nodiscard]] std::uint64_t frames_built() const;

  /// Clamps a requested rate to a divisor of the loop rate within [1, max] Hz.
  [[nodiscard]] double clamp_rate(double requested_hz) const;
  [[nodiscard]] double max_sample_rate_hz() const noexcept { return s_.max_sample_rate_hz; }

 private:
  void emit_frame();
  std::vector<std::shared_ptr<Client>> snapshot() const;

  HubSettings s_;
  std::size_t samples_per_frame_;
  // Pump-thread state.
  std::vector<Sample> pending_;
  rt::JobKind job_kind_ = rt::JobKind::kRun;
  long long job_id_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t frames_built_ = 0;
  std::uint64_t loop_index_ = 0;  ///< index of the next sample within the job (decimation phase)
  std::uint64_t frame_first_index_ = 0;

  mutable std::mutex mu_;  // guards clients_ only; never held while sending
  std::vector<std::weak_ptr<Client>> clients_;
};

}  // namespace shakelab::server::telemetry

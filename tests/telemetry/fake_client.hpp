#pragma once
// A hub client that records what it is offered, for the hub tests.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/telemetry/hub.hpp"

namespace shakelab::server::telemetry::testing {

class FakeClient : public Client {
 public:
  explicit FakeClient(double rate_hz) : rate_hz_(rate_hz) {}
  double rate_hz() const override { return rate_hz_; }
  void offer_frame(std::shared_ptr<const std::string> frame) override {
    std::lock_guard lk(mu_);
    frames.push_back(std::move(frame));
  }
  void send_message(std::shared_ptr<const std::string> msg) override {
    std::lock_guard lk(mu_);
    messages.push_back(std::move(msg));
  }
  std::vector<nlohmann::json> parsed_frames() const {
    std::lock_guard lk(mu_);
    std::vector<nlohmann::json> out;
    for (const auto& f : frames) out.push_back(nlohmann::json::parse(*f));
    return out;
  }

  std::vector<nlohmann::json> parsed_messages() const {
    std::lock_guard lk(mu_);
    std::vector<nlohmann::json> out;
    for (const auto& m : messages) out.push_back(nlohmann::json::parse(*m));
    return out;
  }

  std::vector<std::shared_ptr<const std::string>> frames;
  std::vector<std::shared_ptr<const std::string>> messages;

 private:
  double rate_hz_;
  mutable std::mutex mu_;
};

/// Sample i of a stream carries i in every signal (with distinct signs/offsets), so a frame's
/// values say exactly which loop samples it kept.
inline Sample indexed_sample(std::size_t i, double dt_s) {
  const double v = static_cast<double>(i);
  // job id (the hub is told it apart), t, aref, a, err, x, dp, ysp, u, rms
  return Sample{0, v * dt_s, v, v + 0.5, -v, 2 * v, 3 * v, 4 * v, 5 * v, v / 1000.0};
}

}  // namespace shakelab::server::telemetry::testing

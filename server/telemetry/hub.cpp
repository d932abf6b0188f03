#include "server/telemetry/hub.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "api/mapping.hpp"

namespace shakelab::server::telemetry {

Hub::Hub(HubSettings s) : s_(s) {
  samples_per_frame_ = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(s_.loop_rate_hz / s_.frame_rate_hz)));
  pending_.reserve(samples_per_frame_);
}

void Hub::add(const std::shared_ptr<Client>& c) {
  std::lock_guard lk(mu_);
  clients_.push_back(c);
}

void Hub::remove(const Client* c) {
  std::lock_guard lk(mu_);
  clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                [c](const std::weak_ptr<Client>& w) {
                                  auto sp = w.lock();
                                  return !sp || sp.get() == c;
                                }),
                 clients_.end());
}

std::size_t Hub::client_count() const {
  std::lock_guard lk(mu_);
  return clients_.size();
}

std::vector<std::shared_ptr<Client>> Hub::snapshot() const {
  std::vector<std::shared_ptr<Client>> out;
  std::lock_guard lk(mu_);
  out.reserve(clients_.size());
  for (const auto& w : clients_)
    if (auto sp = w.lock()) out.push_back(std::move(sp));
  return out;
}

double Hub::clamp_rate(double requested_hz) const {
  const double r = std::clamp(requested_hz, 1.0, s_.max_sample_rate_hz);
  // Decimation factor is an integer number of loop samples.
  const double factor = std::max(1.0, std::round(s_.loop_rate_hz / r));
  return s_.loop_rate_hz / factor;
}

void Hub::push(const Sample* samples, std::size_t n, rt::JobKind kind, long long job_id) {
  if (job_id != job_id_ || kind != job_kind_) {
    flush();
    job_kind_ = kind;
    job_id_ = job_id;
    loop_index_ = 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (pending_.empty()) frame_first_index_ = loop_index_;
    pending_.push_back(samples[i]);
    ++loop_index_;
    if (pending_.size() >= samples_per_frame_) emit_frame();
  }
}

void Hub::flush() {
  if (!pending_.empty()) emit_frame();
}

std::uint64_t Hub::frames_built() const { return frames_built_; }

void Hub::emit_frame() {
  const auto clients = snapshot();
  if (!clients.empty()) {
    // One serialisation per distinct decimation factor. Decimation is phase-locked to the job
    // (sample k of the job is kept when k % factor == 0), so concatenated frames equal the
    // archived signals decimated the same way.
    std::map<std::size_t, std::shared_ptr<const std::string>> by_factor;
    const double dt = 1.0 / s_.loop_rate_hz;
    for (const auto& c : clients) {
      const std::size_t factor = static_cast<std::size_t>(
          std::max(1.0, std::round(s_.loop_rate_hz / clamp_rate(c->rate_hz()))));
      auto& text = by_factor[factor];
      if (!text) {
        nlohmann::json f;
        f["type"] = "frame";
        f["seq"] = seq_;
        f["dt_s"] = dt * static_cast<double>(factor);
        f["job"] = api::to_json(
            job_id_ ? std::optional<api::JobRef>(api::JobRef{job_kind_, job_id_}) : std::nullopt);
        std::vector<double> cols[kSignalCount];
        std::vector<double> t;
        for (std::size_t i = 0; i < pending_.size(); ++i) {
          if ((frame_first_index_ + i) % factor != 0) continue;
          const Sample& s = pending_[i];
          t.push_back(s.t_s);
          const double vals[kSignalCount] = {s.aref_m_s2, s.a_m_s2, s.err_m_s2, s.x_m,
                                             s.dp_n_s,    s.ysp_m,  s.u_v};
          for (int k = 0; k < kSignalCount; ++k) cols[k].push_back(vals[k]);
        }
        f["t0_s"] = t.empty() ? pending_.front().t_s : t.front();
        f["first_index"] = (frame_first_index_ + factor - 1) / factor;
        auto& samples = f["samples"];
        samples = nlohmann::json::object();
        for (int k = 0; k < kSignalCount; ++k) samples[kSignalNames[k]] = std::move(cols[k]);
        f["rms_error_m_s2"] = pending_.back().rms_err_m_s2;
        text = std::make_shared<const std::string>(f.dump());
      }
      c->offer_frame(text);
    }
    ++frames_built_;
  }
  ++seq_;
  pending_.clear();
}

void Hub::broadcast(const std::string& json_text) {
  auto msg = std::make_shared<const std::string>(json_text);
  for (const auto& c : snapshot()) c->send_message(msg);
}

}  // namespace shakelab::server::telemetry

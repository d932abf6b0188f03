#pragma once
/// @file Requests by route and status, for /metrics.
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace shakelab::server::http {

class RequestMetrics {
 public:
  void count(const std::string& method, const std::string& route, unsigned status) {
    std::lock_guard lk(mu_);
    ++counts_[{method + " " + route, status}];
  }
  std::string text() const {
    std::string o =
        "# HELP shakelab_http_requests_total HTTP requests by route and status.\n"
        "# TYPE shakelab_http_requests_total counter\n";
    std::lock_guard lk(mu_);
    for (const auto& [k, v] : counts_) {
      const auto sp = k.first.find(' ');
      o += "shakelab_http_requests_total{method=\"" + k.first.substr(0, sp) + "\",route=\"" +
           k.first.substr(sp + 1) + "\",status=\"" + std::to_string(k.second) + "\"} " +
           std::to_string(v) + "\n";
    }
    return o;
  }

 private:
  mutable std::mutex mu_;
  std::map<std::pair<std::string, unsigned>, unsigned long long> counts_;
};

}  // namespace shakelab::server::http

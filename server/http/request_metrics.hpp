#pragma once
/// @file Requests by route and status, for /metrics.
#include <algorithm>
#include <iterator>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

#include "server/metrics/prometheus.hpp"

namespace shakelab::server::http {

class RequestMetrics {
 public:
  /// `route` is a route pattern, "(static)" or "(unmatched)"; a method other than the standard
  /// ones is counted as "other": any token is a method to the HTTP parser, and one series per
  /// invented method would let anonymous clients grow the table and /metrics without bound
  /// (found by the http fuzz target).
  void count(const std::string& method, const std::string& route, unsigned status) {
    static constexpr std::string_view kKnown[] = {"GET",    "HEAD",  "POST",   "PUT",
                                                  "DELETE", "PATCH", "OPTIONS"};
    const bool known = std::find(std::begin(kKnown), std::end(kKnown), method) != std::end(kKnown);
    std::lock_guard lk(mu_);
    ++counts_[{(known ? method : std::string("other")) + " " + route, status}];
  }
  std::string text() const {
    metrics::PrometheusText p;
    p.family("shakelab_http_requests_total", "counter", "HTTP requests by route and status.");
    std::lock_guard lk(mu_);
    for (const auto& [k, v] : counts_) {
      const std::string_view key = k.first;
      const auto sp = key.find(' ');
      p.sample("shakelab_http_requests_total",
               {{"method", key.substr(0, sp)},
                {"route", key.substr(sp + 1)},
                {"status", std::to_string(k.second)}},
               v);
    }
    return p.str();
  }

 private:
  mutable std::mutex mu_;
  std::map<std::pair<std::string, unsigned>, unsigned long long> counts_;
};

}  // namespace shakelab::server::http

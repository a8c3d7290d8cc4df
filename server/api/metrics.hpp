#pragma once
// Counters for GET /metrics (Prometheus text format 0.0.4).
#include <atomic>
#include <map>
#include <mutex>
#include <string>

namespace wb::api {

class HttpMetrics {
public:
  void count(const std::string &method, int status) {
    std::lock_guard lk(mu_);
    ++requests_[{method, status}];
  }
  std::map<std::pair<std::string, int>, long long> snapshot() const {
    std::lock_guard lk(mu_);
    return requests_;
  }

private:
  mutable std::mutex mu_;
  std::map<std::pair<std::string, int>, long long> requests_;
};

} // namespace wb::api

#pragma once
// Rendered plots kept in memory, least recently used out first, bounded in bytes. Keys name
// the run (or sweep and its state), the plot and every option, so an entry never goes stale:
// a run's result does not change once it succeeded.
#include <cstddef>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

namespace wb::api {

class PlotCache {
public:
  explicit PlotCache(std::size_t max_bytes = 64u << 20) : max_(max_bytes) {}

  std::optional<std::string> get(const std::string &key) {
    std::lock_guard lk(mu_);
    const auto it = index_.find(key);
    if (it == index_.end()) {
      ++misses_;
      return std::nullopt;
    }
    order_.splice(order_.begin(), order_, it->second);
    ++hits_;
    return it->second->second;
  }

  void put(const std::string &key, std::string bytes) {
    std::lock_guard lk(mu_);
    if (bytes.size() > max_ || index_.count(key))
      return;
    bytes_ += bytes.size();
    order_.emplace_front(key, std::move(bytes));
    index_[key] = order_.begin();
    while (bytes_ > max_) {
      bytes_ -= order_.back().second.size();
      index_.erase(order_.back().first);
      order_.pop_back();
    }
  }

  struct Stats {
    std::size_t entries, bytes;
    long long hits, misses;
  };
  Stats stats() const {
    std::lock_guard lk(mu_);
    return {index_.size(), bytes_, hits_, misses_};
  }

private:
  using Entry = std::pair<std::string, std::string>;
  mutable std::mutex mu_;
  std::list<Entry> order_;
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::size_t max_, bytes_ = 0;
  long long hits_ = 0, misses_ = 0;
};

} // namespace wb::api

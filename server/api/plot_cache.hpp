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

  struct Entry {
    std::string bytes, sha256;
  };

  std::optional<Entry> get(const std::string &key) {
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

  void put(const std::string &key, Entry e) {
    std::lock_guard lk(mu_);
    if (e.bytes.size() > max_ || index_.count(key))
      return;
    bytes_ += e.bytes.size();
    order_.emplace_front(key, std::move(e));
    index_[key] = order_.begin();
    while (bytes_ > max_) {
      bytes_ -= order_.back().second.bytes.size();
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
  using Node = std::pair<std::string, Entry>;
  mutable std::mutex mu_;
  std::list<Node> order_;
  std::unordered_map<std::string, std::list<Node>::iterator> index_;
  std::size_t max_, bytes_ = 0;
  long long hits_ = 0, misses_ = 0;
};

} // namespace wb::api

#include "queue/writer.hpp"

#include "store/db.hpp"

#include <chrono>

namespace wb::queue {

Writer::Writer(const std::string &db_path, int max_batch, double commit_latency_ms)
    : db_(db_path), max_batch_(max_batch), commit_latency_ms_(commit_latency_ms),
      thread_([this] { loop(); }) {}

Writer::~Writer() {
  {
    std::lock_guard lk(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Writer::enqueue(Op op) {
  {
    std::lock_guard lk(mu_);
    if (stopping_) {
      op.done(std::make_exception_ptr(store::DbError(0, "database writer is stopping")));
      return;
    }
    ops_.push_back(std::move(op));
  }
  cv_.notify_one();
}

Writer::Stats Writer::stats() const {
  std::lock_guard lk(mu_);
  return stats_;
}

void Writer::loop() {
  std::vector<Op> batch;
  std::vector<std::exception_ptr> errors;
  for (;;) {
    batch.clear();
    {
      std::unique_lock lk(mu_);
      cv_.wait(lk, [&] { return stopping_ || !ops_.empty(); });
      if (ops_.empty() && stopping_)
        return;
      while (!ops_.empty() && static_cast<int>(batch.size()) < max_batch_) {
        batch.push_back(std::move(ops_.front()));
        ops_.pop_front();
      }
    }
    errors.assign(batch.size(), nullptr);
    std::exception_ptr commit_error;
    try {
      db_.exec("BEGIN IMMEDIATE");
      for (std::size_t i = 0; i < batch.size(); ++i) {
        db_.exec("SAVEPOINT op");
        try {
          batch[i].run(db_);
          db_.exec("RELEASE op");
        } catch (...) {
          errors[i] = std::current_exception();
          db_.exec("ROLLBACK TO op");
          db_.exec("RELEASE op");
        }
      }
      db_.exec("COMMIT");
      if (commit_latency_ms_ > 0)
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(commit_latency_ms_));
    } catch (...) {
      commit_error = std::current_exception();
      try {
        db_.exec("ROLLBACK");
      } catch (...) {
      }
    }
    {
      std::lock_guard lk(mu_);
      stats_.transactions++;
      stats_.operations += static_cast<long long>(batch.size());
      if (commit_error)
        stats_.failed_commits++;
    }
    for (std::size_t i = 0; i < batch.size(); ++i)
      batch[i].done(commit_error ? commit_error : errors[i]);
  }
}

} // namespace wb::queue

#pragma once
// The one writer connection of the process, with group commit.
//
// synchronous=FULL costs one fsync per commit (about 240 commits/s on our machines), so the
// writer thread takes every operation waiting when it is free and runs them all in one
// BEGIN IMMEDIATE ... COMMIT, each inside its own SAVEPOINT (an operation that throws is
// rolled back alone and its caller gets the exception). A caller's future is fulfilled only
// after COMMIT returned: "202 Accepted" still means "on disk".
#include "store/db.hpp"

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <thread>

namespace wb::queue {

class Writer {
public:
  // commit_latency_ms > 0 sleeps after every COMMIT: a benchmark knob that emulates a disk
  // with a slow fsync (bench/load.sh), never set in production
  explicit Writer(const std::string &db_path, int max_batch = 1024, double commit_latency_ms = 0);
  ~Writer(); // drains pending operations, then closes the connection
  Writer(const Writer &) = delete;
  Writer &operator=(const Writer &) = delete;

  // Runs f(db) inside the next batch transaction; the future is ready after COMMIT.
  template <class F> auto submit(F f) -> std::future<std::invoke_result_t<F, store::Db &>> {
    using R = std::invoke_result_t<F, store::Db &>;
    auto promise = std::make_shared<std::promise<R>>();
    auto slot = std::make_shared<std::optional<std::conditional_t<std::is_void_v<R>, int, R>>>();
    Op op;
    op.run = [f = std::move(f), slot](store::Db &db) mutable {
      if constexpr (std::is_void_v<R>) {
        f(db);
        slot->emplace(0);
      } else {
        slot->emplace(f(db));
      }
    };
    op.done = [promise, slot](std::exception_ptr e) {
      if (e)
        promise->set_exception(e);
      else if constexpr (std::is_void_v<R>)
        promise->set_value();
      else
        promise->set_value(std::move(**slot));
    };
    auto fut = promise->get_future();
    enqueue(std::move(op));
    return fut;
  }
  // submit and wait
  template <class F> auto run(F f) { return submit(std::move(f)).get(); }

  struct Stats {
    long long transactions = 0, operations = 0, failed_commits = 0;
  };
  Stats stats() const;

private:
  struct Op {
    std::function<void(store::Db &)> run;
    std::function<void(std::exception_ptr)> done;
  };
  void enqueue(Op op);
  void loop();

  store::Db db_;
  int max_batch_;
  double commit_latency_ms_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Op> ops_;
  bool stopping_ = false;
  Stats stats_;
  std::thread thread_;
};

} // namespace wb::queue

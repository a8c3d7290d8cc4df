#pragma once
// The worker pool: N threads, each claiming a job, running it through an executor and
// recording the outcome (finish and claim-next in one transaction), plus one supervisor
// thread that writes heartbeats with progress, enforces time limits, relays cancellation and
// reaps expired leases. A worker never throws out of its loop: a failing run ends failed with
// a reason, an infrastructure failure goes to retry_wait.
#include "queue/job_queue.hpp"
#include "workers/artifact_store.hpp"
#include "workers/executor.hpp"
#include "workers/plot_renderer.hpp"

#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace wb::workers {

struct PoolConfig {
  int workers = 2;
  std::string boot_id;               // owner ids are "<boot_id>/w<n>"
  double heartbeat_s = 1.0;          // heartbeat (and progress) write interval
  double reap_s = 5.0;               // reaper interval
  double child_threshold_work = 2e6; // blade-element evaluations above which a child runs it
  ChildOptions child;                // engine path, scratch dir, memory limit
  PlotRenderer *plots = nullptr;     // renders each succeeded run's plots (output.plots); none
};

struct PoolStats {
  std::atomic<long long> succeeded{0}, failed{0}, cancelled{0}, timed_out{0}, retried{0}, lost{0};
  // run duration histogram (seconds, claim to finish), Prometheus buckets
  static constexpr double kBuckets[] = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                                        1,     2.5,  5,     10,   30,  60,   300};
  std::atomic<long long> bucket_counts[std::size(kBuckets) + 1] = {};
  std::atomic<long long> duration_count{0};
  std::atomic<double> duration_sum_s{0};
  void observe(double seconds);
};

class WorkerPool {
public:
  WorkerPool(queue::JobQueue &q, const ArtifactStore &artifacts, PoolConfig cfg);
  ~WorkerPool();
  void start();
  // Graceful stop: no new claims; running jobs get `drain_s` to finish, then are stopped and
  // re-queued (not counted as a retry). Returns when every worker thread has ended.
  void stop(double drain_s);
  int busy() const;
  const PoolStats &stats() const { return stats_; }
  int size() const { return cfg_.workers; }

private:
  struct Slot {
    std::mutex mu;
    std::optional<queue::Claim> job;
    std::shared_ptr<RunContext> ctx;
    double progress = 0;
    std::string message;
  };
  void worker_loop(int index);
  void supervisor_loop();
  std::optional<queue::Finish> execute(int index, const queue::Claim &c);
  void add_plots(Slot &slot, const queue::Claim &c, const RunContext &ctx, Outcome &o);

  queue::JobQueue &q_;
  const ArtifactStore &artifacts_;
  PoolConfig cfg_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<std::thread> threads_;
  std::thread supervisor_;
  std::atomic<bool> stopping_{false}; // no new claims
  std::atomic<bool> draining_{false}; // running jobs are stopped for shutdown
  std::atomic<bool> supervisor_stop_{false};
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  PoolStats stats_;
};

} // namespace wb::workers

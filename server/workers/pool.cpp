#include "workers/pool.hpp"

#include "store/db.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace wb::workers {

using store::now_ms;

void PoolStats::observe(double s) {
  std::size_t i = 0;
  while (i < std::size(kBuckets) && s > kBuckets[i])
    ++i;
  bucket_counts[i].fetch_add(1);
  duration_count.fetch_add(1);
  double cur = duration_sum_s.load();
  while (!duration_sum_s.compare_exchange_weak(cur, cur + s)) {
  }
}

WorkerPool::WorkerPool(queue::JobQueue &q, const ArtifactStore &artifacts, PoolConfig cfg)
    : q_(q), artifacts_(artifacts), cfg_(std::move(cfg)) {
  for (int i = 0; i < cfg_.workers; ++i)
    slots_.push_back(std::make_unique<Slot>());
  q_.on_cancel_requested([this](std::int64_t id) {
    for (auto &s : slots_) {
      std::lock_guard lk(s->mu);
      if (s->job && s->job->id == id && s->ctx)
        s->ctx->request_stop(StopReason::kCancel);
    }
  });
}

WorkerPool::~WorkerPool() {
  stop(0);
  q_.on_cancel_requested({});
}

void WorkerPool::start() {
  for (int i = 0; i < cfg_.workers; ++i)
    threads_.emplace_back([this, i] { worker_loop(i); });
  supervisor_ = std::thread([this] { supervisor_loop(); });
}

int WorkerPool::busy() const {
  int n = 0;
  for (const auto &s : slots_) {
    std::lock_guard lk(s->mu);
    n += s->job ? 1 : 0;
  }
  return n;
}

void WorkerPool::stop(double drain_s) {
  if (threads_.empty() && !supervisor_.joinable())
    return;
  stopping_.store(true);
  q_.wake(); // idle workers are waiting for a change
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(drain_s);
  while (busy() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  draining_.store(true);
  for (auto &s : slots_) {
    std::lock_guard lk(s->mu);
    if (s->ctx)
      s->ctx->request_stop(StopReason::kShutdown);
  }
  stop_cv_.notify_all();
  q_.wake();
  for (auto &t : threads_)
    t.join();
  threads_.clear();
  supervisor_stop_.store(true);
  stop_cv_.notify_all();
  if (supervisor_.joinable())
    supervisor_.join();
}

std::optional<queue::Finish> WorkerPool::execute(int index, const queue::Claim &c) {
  Slot &slot = *slots_[index];
  auto ctx = std::make_shared<RunContext>();
  ctx->progress = [&slot](double f, const std::string &m) {
    std::lock_guard lk(slot.mu);
    slot.progress = f;
    slot.message = m;
  };
  {
    std::lock_guard lk(slot.mu);
    slot.job = c;
    slot.ctx = ctx;
    slot.progress = 0;
    slot.message = "started";
  }
  if (draining_.load())
    ctx->request_stop(StopReason::kShutdown);
  const auto t0 = std::chrono::steady_clock::now();
  Outcome o;
  try {
    if (c.kind != "quasi_steady") {
      o.kind = Outcome::kFailed;
      o.error_code = "unsupported_kind";
      o.error_message = "this server cannot run kind '" + c.kind + "'";
    } else if (c.work > cfg_.child_threshold_work) {
      o = run_in_child(c, *ctx, cfg_.child);
    } else {
      o = run_in_thread(c, *ctx);
    }
  } catch (const std::exception &e) {
    o = Outcome{};
    o.kind = Outcome::kInfrastructure;
    o.error_code = "worker_error";
    o.error_message = e.what();
  }
  if (o.kind == Outcome::kSucceeded && cfg_.plots)
    add_plots(slot, c, *ctx, o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard lk(slot.mu);
    slot.job.reset();
    slot.ctx.reset();
  }

  queue::Finish f;
  f.id = c.id;
  f.attempt = c.attempt;
  f.owner = c.owner;
  auto infrastructure = [&](const std::string &code, const std::string &msg) {
    try {
      if (q_.retry_later(c, code, msg))
        stats_.retried.fetch_add(1);
    } catch (const std::exception &e) {
      std::cerr << "wingbeat-server: run " << c.id << ": cannot record retry: " << e.what() << "\n";
    }
    return std::optional<queue::Finish>{};
  };
  if (o.kind == Outcome::kStopped) {
    switch (ctx->stop_reason()) {
    case StopReason::kShutdown:
      try {
        q_.requeue(c);
      } catch (const std::exception &e) {
        std::cerr << "wingbeat-server: run " << c.id << ": requeue failed: " << e.what() << "\n";
      }
      return std::nullopt;
    case StopReason::kLeaseLost:
      stats_.lost.fetch_add(1);
      return std::nullopt; // someone else owns it now: drop the result
    case StopReason::kTimeout:
      f.state = "timed_out";
      f.error_code = "time_limit";
      char limit[32];
      std::snprintf(limit, sizeof limit, "%g", c.time_limit_s);
      f.error_message = std::string("the run exceeded its time limit of ") + limit + " s";
      break;
    default:
      f.state = "cancelled";
      f.error_code = "cancelled";
      f.error_message = "cancelled while running";
      break;
    }
  } else if (o.kind == Outcome::kInfrastructure) {
    return infrastructure(o.error_code, o.error_message);
  } else if (o.kind == Outcome::kFailed) {
    f.state = "failed";
    f.error_code = o.error_code;
    f.error_message = o.error_message;
  } else {
    f.state = "succeeded";
    f.summary_json = std::move(o.summary_json);
    f.result_json = std::move(o.result_json);
    try {
      for (const auto &a : o.artifacts)
        f.artifacts.push_back(artifacts_.put(c.id, c.attempt, a.name, a.media_type, a.bytes));
    } catch (const std::exception &e) {
      return infrastructure("io", std::string("cannot store artifacts: ") + e.what());
    }
  }
  stats_.observe(seconds);
  return f;
}

// the standard plots as artifacts, when the spec's output.plots is on (default); a plot that
// cannot be rendered is logged and left out: the physics result stands without it. A stop
// (cancel, time limit, shutdown) that arrives meanwhile ends the plotting, not the run: its
// result is complete, so it is recorded with the plots rendered so far.
void WorkerPool::add_plots(Slot &slot, const queue::Claim &c, const RunContext &ctx, Outcome &o) {
  try {
    const Json spec = Json::parse(c.resolved_json);
    const Json::json_pointer flag("/output/plots");
    if (spec.contains(flag) && spec.at(flag).is_boolean() && !spec.at(flag).get<bool>())
      return;
    const auto result = std::find_if(o.artifacts.begin(), o.artifacts.end(),
                                     [](const auto &a) { return a.name == "result.json"; });
    if (result == o.artifacts.end())
      return;
    {
      std::lock_guard lk(slot.mu);
      slot.message = "rendering plots";
    }
    const auto stop = [&ctx] { return ctx.stop_reason() != StopReason::kNone; };
    for (auto &p : standard_plots(*cfg_.plots, result->bytes, "run " + std::to_string(c.id), stop))
      o.artifacts.push_back({std::move(p.name), "image/png", std::move(p.bytes)});
  } catch (const std::exception &e) {
    std::cerr << "wingbeat-server: run " << c.id << ": plots not rendered: " << e.what() << "\n";
  }
}

void WorkerPool::worker_loop(int index) {
  const std::string owner = cfg_.boot_id + "/w" + std::to_string(index);
  std::optional<queue::Finish> done;
  int db_failures = 0;
  while (true) {
    const bool claim = !stopping_.load();
    if (!claim && !done)
      break;
    const std::uint64_t seen = q_.change_count();
    queue::JobQueue::FinishClaim fc;
    try {
      fc = q_.finish_and_claim(done, claim ? owner : "");
      db_failures = 0;
    } catch (const std::exception &e) {
      // the database is unavailable: keep the outcome and try again (the lease may expire,
      // in which case the fenced write is refused and the run is retried elsewhere)
      std::cerr << "wingbeat-server: worker " << index << ": " << e.what() << "\n";
      std::unique_lock lk(stop_mu_);
      stop_cv_.wait_for(
          lk, std::chrono::milliseconds(std::min(5000, 100 << std::min(db_failures++, 6))));
      if (draining_.load() && db_failures > 3)
        break;
      continue;
    }
    if (done) {
      if (!fc.finished) {
        stats_.lost.fetch_add(1);
        artifacts_.remove_attempt(done->id, done->attempt);
      } else if (done->state == "succeeded")
        stats_.succeeded.fetch_add(1);
      else if (done->state == "failed")
        stats_.failed.fetch_add(1);
      else if (done->state == "cancelled")
        stats_.cancelled.fetch_add(1);
      else if (done->state == "timed_out")
        stats_.timed_out.fetch_add(1);
      done.reset();
    }
    if (fc.next) {
      done = execute(index, *fc.next);
      continue;
    }
    if (!claim)
      break;
    q_.wait_for_change(seen, 500); // new submissions wake us; retry_wait runs come due
  }
}

void WorkerPool::supervisor_loop() {
  auto next_beat = std::chrono::steady_clock::now();
  auto next_reap = next_beat;
  while (!supervisor_stop_.load()) {
    {
      std::unique_lock lk(stop_mu_);
      stop_cv_.wait_for(lk, std::chrono::milliseconds(50));
    }
    const std::int64_t now = now_ms();
    std::vector<queue::Beat> beats;
    const auto tnow = std::chrono::steady_clock::now();
    const bool beat_due = tnow >= next_beat;
    for (auto &s : slots_) {
      std::lock_guard lk(s->mu);
      if (!s->job || !s->ctx)
        continue;
      const double elapsed_s = static_cast<double>(now - s->job->claimed_at) / 1000.0;
      if (elapsed_s > s->job->time_limit_s)
        s->ctx->request_stop(StopReason::kTimeout);
      if (beat_due)
        beats.push_back({s->job->id, s->job->attempt, s->job->owner, s->progress, s->message});
    }
    if (beat_due) {
      next_beat = tnow + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(cfg_.heartbeat_s));
      try {
        const queue::BeatResult r = q_.heartbeat(beats);
        for (auto &s : slots_) {
          std::lock_guard lk(s->mu);
          if (!s->job || !s->ctx)
            continue;
          for (auto id : r.lost)
            if (id == s->job->id)
              s->ctx->request_stop(StopReason::kLeaseLost);
          for (auto id : r.cancel_requested)
            if (id == s->job->id)
              s->ctx->request_stop(StopReason::kCancel);
        }
      } catch (const std::exception &e) {
        std::cerr << "wingbeat-server: heartbeat failed: " << e.what() << "\n";
      }
    }
    if (tnow >= next_reap && !draining_.load()) {
      next_reap = tnow + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(cfg_.reap_s));
      try {
        q_.reap();
      } catch (const std::exception &e) {
        std::cerr << "wingbeat-server: reaper failed: " << e.what() << "\n";
      }
    }
  }
}

} // namespace wb::workers

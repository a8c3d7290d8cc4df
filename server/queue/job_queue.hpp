#pragma once
// The durable job queue on SQLite (SERVICE.md): states, claim, leases with heartbeats and
// fenced writes, reaper, retries with capped exponential backoff, cancellation, idempotency.
//
//   queued ──claim──> running ──> succeeded | failed | cancelled | timed_out
//     ^                  │ lease lost, crash, I/O (infrastructure only)
//     └── retry_wait <───┘        (after max_retries: failed)
//
// Every write goes through the Writer (group commit). Every write by a worker is fenced by
// (id, lease_owner, attempt): zero rows changed means the lease was lost and the result is
// dropped. Times are ms since the Unix epoch.
#include "queue/writer.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace wb::queue {

inline constexpr const char *kStates[] = {"queued", "running",   "retry_wait", "succeeded",
                                          "failed", "cancelled", "timed_out"};
bool is_terminal(const std::string &state);

struct Limits {
  int max_queued = 10000;    // queued + retry_wait runs; submissions above -> 429
  int max_retries = 3;       // infrastructure retries per run
  double lease_s = 30;       // lease length; heartbeats renew it
  double backoff_base_s = 1; // retry delay base * 2^retries, capped, +-25 % jitter
  double backoff_max_s = 60;
};

struct NewRun {
  std::string kind = "quasi_steady";
  std::string preset;
  std::string spec_json, resolved_json, spec_hash;
  double work = 0; // blade-element evaluations
  std::optional<std::string> idempotency_key;
  double time_limit_s = 600;
  std::optional<std::int64_t> sweep_id;
  int sweep_index = 0;
  std::string params_json; // sweep member parameters (or empty)
  int priority = 0;
};

struct SubmitResult {
  enum Status { kCreated, kDuplicate, kConflict, kQueueFull } status = kCreated;
  std::int64_t id = 0; // the new run, or the earlier run with the same idempotency key
};

struct Claim {
  std::int64_t id = 0;
  int attempt = 0;
  std::string owner, kind, resolved_json;
  double time_limit_s = 0, work = 0;
  std::int64_t claimed_at = 0;
};

struct ArtifactRecord {
  std::string name, media_type, sha256;
  std::int64_t size = 0;
  std::optional<std::string> file;    // relative to <data>/artifacts
  std::optional<std::string> content; // inline bytes
};

struct Finish {
  std::int64_t id = 0;
  int attempt = 0;
  std::string owner;
  std::string state; // succeeded, failed, cancelled, timed_out
  std::string error_code, error_message;
  std::string summary_json, result_json;
  std::vector<ArtifactRecord> artifacts;
};

struct Beat {
  std::int64_t id = 0;
  int attempt = 0;
  std::string owner;
  double progress = 0;
  std::string message;
};
struct BeatResult {
  std::vector<std::int64_t> lost;             // fence failed: stop and drop the result
  std::vector<std::int64_t> cancel_requested; // cancel asked (by any process)
};

enum class CancelResult { kCancelled, kRequested, kFinished, kNotFound };

class JobQueue {
public:
  JobQueue(Writer &writer, Limits limits);

  const Limits &limits() const { return limits_; }

  SubmitResult submit(const NewRun &run);
  struct SweepResult {
    bool queue_full = false;
    std::int64_t sweep_id = 0;
    std::vector<std::int64_t> run_ids;
  };
  // the sweep row and all its runs in one transaction (all or nothing)
  SweepResult submit_sweep(const std::string &mode, const std::string &base_json,
                           const std::string &parameters_json, std::vector<NewRun> members);

  // Records `done` (fenced) and, when owner is not empty, claims the next runnable job for
  // owner, in one transaction. finished is false when the lease had been lost.
  struct FinishClaim {
    bool finished = false;
    std::optional<Claim> next;
  };
  FinishClaim finish_and_claim(const std::optional<Finish> &done, const std::string &owner);
  std::optional<Claim> claim(const std::string &owner) { return finish_and_claim({}, owner).next; }
  bool finish(const Finish &done) { return finish_and_claim(done, "").finished; }

  BeatResult heartbeat(const std::vector<Beat> &beats);
  CancelResult cancel(std::int64_t id);

  // infrastructure failure of a claimed run: retry_wait with backoff, or failed when the
  // retries are used up; fenced
  bool retry_later(const Claim &c, const std::string &code, const std::string &message);
  // graceful stop: back to queued without counting a retry; fenced
  bool requeue(const Claim &c);

  // expired leases -> retry_wait / failed (or cancelled when a cancel was asked)
  int reap();
  // at start: every running row not owned by this boot is treated as an expired lease
  int reclaim_other_boots(const std::string &boot_id);

  // change notification (long polls, idle workers): a counter bumped after every commit that
  // changed runs, and a wait for it to move past `seen`
  std::uint64_t change_count() const { return changes_.load(); }
  bool wait_for_change(std::uint64_t seen, int timeout_ms);
  void wake() { notify(); } // wakes every waiter (used at stop)
  // hook called (outside the transaction) after a cancel was requested for a running run
  void on_cancel_requested(std::function<void(std::int64_t)> f) { cancel_hook_ = std::move(f); }

private:
  void notify();
  // moves a running row whose lease is gone to retry_wait / failed / cancelled
  void release_lost(store::Db &db, std::int64_t id, int retries, int max_retries,
                    bool cancel_requested, std::int64_t now, const std::string &code,
                    const std::string &message);
  double backoff_ms(int retries);
  // runs selected by select_sql (id, retries, max_retries, cancel_requested) -> release_lost
  int release_selected(const std::string &select_sql,
                       const std::function<void(store::Stmt &)> &bind, const std::string &code,
                       const std::string &message);

  Writer &w_;
  Limits limits_;
  std::atomic<std::uint64_t> changes_{0};
  std::mutex mu_;
  std::condition_variable cv_;
  std::mutex rng_mu_;
  std::mt19937_64 rng_;
  std::function<void(std::int64_t)> cancel_hook_;
};

} // namespace wb::queue

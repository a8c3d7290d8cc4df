#pragma once
// Executors run one claimed job through the engine's study layer and report an Outcome; they
// never throw for anything a run can do (bad spec, divergence, NaN, crash, memory or time
// limit). Two kinds:
//  - in a worker thread (run_in_thread): no process start-up, for small runs;
//  - in a child process, the `wingbeat` command under setrlimit (run_in_child): for runs
//    above a size threshold, so that a crash, a memory blow-up or a hang costs the run, never
//    the server. docs/SERVER.md says why and where the threshold is.
#include "queue/job_queue.hpp"

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace wb::workers {

enum class StopReason : int { kNone = 0, kCancel, kTimeout, kShutdown, kLeaseLost };

struct RunContext {
  std::atomic<bool> stop{false};
  std::atomic<int> reason{0}; // StopReason
  std::function<void(double fraction, const std::string &message)> progress;
  void request_stop(StopReason r) {
    int none = 0;
    reason.compare_exchange_strong(none, static_cast<int>(r));
    stop.store(true);
  }
  StopReason stop_reason() const { return static_cast<StopReason>(reason.load()); }
};

struct Outcome {
  enum Kind {
    kSucceeded,
    kFailed,         // the run's own failure (invalid, numerical, crashed under limits)
    kStopped,        // stop token honoured; RunContext::stop_reason says why
    kInfrastructure, // not the run's fault (I/O, could not start the engine): retry later
  } kind = kFailed;
  std::string error_code, error_message;
  std::string summary_json, result_json; // result document without its time series
  struct Artifact {
    std::string name, media_type, bytes;
  };
  std::vector<Artifact> artifacts;
};

Outcome run_in_thread(const queue::Claim &claim, RunContext &ctx);

struct ChildOptions {
  std::filesystem::path engine;  // the `wingbeat` binary
  std::filesystem::path scratch; // a directory for the child's files (removed afterwards)
  std::size_t memory_limit_bytes = std::size_t(4) << 30; // RLIMIT_AS
  double kill_grace_s = 2;                               // SIGTERM, then SIGKILL after this
};
Outcome run_in_child(const queue::Claim &claim, RunContext &ctx, const ChildOptions &opt);

// result document -> (summary, result without time series, artifacts): shared by both
void split_result(const std::string &result_with_series, const std::string &csv, Outcome &out);

} // namespace wb::workers

#pragma once
// The worker pool on a queue in a temporary folder, with helpers that wait for a run to reach
// a state (the waits only guard against a hang: they are never a speed requirement).
#include "queue_fixture.hpp"
#include "workers/artifact_store.hpp"
#include "workers/pool.hpp"

#include <fstream>
#include <functional>
#include <sstream>

namespace wbtest {

// long enough to be still running when a test stops it (about 8 s in a release build)
inline NewRun big_run() { return engine_run(200, 2000, 50); }

constexpr double kHangGuard_s = 180;

struct ArtifactRow {
  std::string name, media_type, sha256;
  std::int64_t size = 0;
  std::optional<std::string> file, content;
};

inline std::vector<ArtifactRow> artifacts_of(Writer &w, std::int64_t run_id) {
  return w.run([run_id](Db &db) {
    auto s = db.prepare("SELECT name, media_type, sha256, size, file, content FROM artifacts "
                        "WHERE run_id=? ORDER BY name");
    s.bind(1, run_id);
    std::vector<ArtifactRow> out;
    while (s.step())
      out.push_back({s.text(0), s.text(1), s.text(2), s.i64(3), s.opt_text(4), s.opt_text(5)});
    return out;
  });
}

// a run's own failure: failed at its first attempt with this code, never retried
inline void expect_own_failure(const RunRow &r, const std::string &code) {
  EXPECT_EQ(r.state, "failed");
  EXPECT_EQ(r.error_code, code) << r.error_message;
  EXPECT_EQ(r.retries, 0) << "a run's own failure is not retried";
  EXPECT_EQ(r.attempt, 1);
}

inline std::string slurp(const std::filesystem::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class PoolTest : public QueueTest {
protected:
  PoolTest() : artifacts_(db_.dir.path / "artifacts") {}
  void TearDown() override { pool_.reset(); }

  static wb::workers::PoolConfig config() {
    wb::workers::PoolConfig c;
    c.workers = 2;
    c.boot_id = "t";
    c.heartbeat_s = 0.05;
    c.child_threshold_work = 1e12; // in the worker threads unless a test asks for the child
    return c;
  }
  void start(const wb::workers::PoolConfig &cfg = config(), const Limits &limits = {}) {
    open(limits);
    start_pool(cfg);
  }
  // the pool on the queue already opened
  void start_pool(const wb::workers::PoolConfig &cfg) {
    pool_ = std::make_unique<wb::workers::WorkerPool>(q(), artifacts_, cfg);
    pool_->start();
  }
  wb::workers::WorkerPool &pool() { return *pool_; }

  // polls the run until pred holds (or the hang guard runs out: a test failure)
  RunRow wait_for(std::int64_t id, const std::function<bool(const RunRow &)> &pred,
                  const std::string &what) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(kHangGuard_s);
    RunRow r = row(id);
    while (!pred(r)) {
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "run " << id << " never became " << what << " (state " << r.state << ")";
        return r;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      r = row(id);
    }
    return r;
  }
  RunRow wait_terminal(std::int64_t id) {
    return wait_for(
        id, [](const RunRow &r) { return wb::queue::is_terminal(r.state); }, "terminal");
  }
  // running, with progress written by a heartbeat (or ended: a failure)
  RunRow wait_running(std::int64_t id) {
    const RunRow r = wait_for(
        id,
        [](const RunRow &x) {
          return wb::queue::is_terminal(x.state) || (x.state == "running" && x.progress > 0);
        },
        "running with progress");
    EXPECT_EQ(r.state, "running") << r.error_code << ": " << r.error_message;
    return r;
  }
  void wait_until(const std::function<bool()> &pred, const std::string &what) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(kHangGuard_s);
    while (!pred()) {
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "never happened: " << what;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  RunRow run_to_end(const NewRun &r) { return wait_terminal(submit(r)); }
  // a big run with a time limit far below its length, to its end
  RunRow run_over_time_limit() {
    NewRun run = big_run();
    run.time_limit_s = 0.3;
    return run_to_end(run);
  }

  // the bytes of an artifact (inline or in its file); checks its size and sha256
  std::string artifact_bytes(const ArtifactRow &a) {
    const std::string bytes = a.content ? *a.content : slurp(artifacts_.path_of(a.file.value()));
    EXPECT_EQ(static_cast<std::int64_t>(bytes.size()), a.size) << a.name;
    EXPECT_EQ(wb::workers::sha256_hex(bytes), a.sha256) << a.name;
    return bytes;
  }
  // a succeeded run with its summary, its lean result and an intact result.json
  void expect_succeeded_with_result(const RunRow &r, std::int64_t id) {
    EXPECT_EQ(r.state, "succeeded") << r.error_code << ": " << r.error_message;
    EXPECT_DOUBLE_EQ(r.progress, 1.0);
    ASSERT_FALSE(r.summary_json.empty());
    const auto summary = wb::Json::parse(r.summary_json);
    EXPECT_TRUE(summary.is_object() && !summary.empty()) << r.summary_json;
    ASSERT_FALSE(r.result_json.empty());
    EXPECT_FALSE(wb::Json::parse(r.result_json).contains("time_series"));
    const auto arts = artifacts_of(w(), id);
    ASSERT_FALSE(arts.empty());
    EXPECT_EQ(arts[0].name, "result.json");
    EXPECT_EQ(arts[0].media_type, "application/json");
    EXPECT_EQ(wb::Json::parse(artifact_bytes(arts[0])).at("summary"), summary);
  }

  wb::workers::ArtifactStore artifacts_;
  std::unique_ptr<wb::workers::WorkerPool> pool_;
};

} // namespace wbtest

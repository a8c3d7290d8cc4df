// The child-process executor through the pool: the `wingbeat` command under setrlimit runs
// the job, reports progress on a pipe, is stopped by SIGTERM, and its failures end the run.
#include "pool_fixture.hpp"

#include <limits>

namespace wbtest {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitizedEngine = true;
#else
constexpr bool kSanitizedEngine = false;
#endif

class ChildPoolTest : public PoolTest {
protected:
  std::filesystem::path scratch() const { return db_.dir.path / "scratch"; }
  wb::workers::PoolConfig child_config(const std::filesystem::path &engine = WB_CLI_PATH) {
    auto cfg = config();
    cfg.child_threshold_work = 0; // every run in a child
    cfg.child.engine = engine;
    cfg.child.scratch = scratch();
    // an AddressSanitizer engine reserves terabytes of shadow address space: no RLIMIT_AS
    if (kSanitizedEngine)
      cfg.child.memory_limit_bytes = std::numeric_limits<std::size_t>::max();
    return cfg;
  }
  // nothing left in the scratch folder once the run ended
  void expect_scratch_clean() {
    std::error_code ec;
    auto it = std::filesystem::directory_iterator(scratch(), ec);
    EXPECT_TRUE(ec || it == std::filesystem::directory_iterator{})
        << "left in scratch: " << it->path();
  }
};

TEST_F(ChildPoolTest, SmallRunSucceedsThroughTheChild) {
  start(child_config());
  const auto id = submit(engine_run(5, 80));
  const RunRow r = wait_terminal(id);
  expect_succeeded_with_result(r, id);
  EXPECT_EQ(r.attempt, 1);
  expect_scratch_clean();
}

TEST_F(ChildPoolTest, CancellingAChildRunEndsCancelled) {
  start(child_config());
  const auto id = submit(big_run());
  wait_running(id); // progress came through the child's pipe
  EXPECT_EQ(q().cancel(id), wb::queue::CancelResult::kRequested);
  const RunRow r = wait_terminal(id);
  EXPECT_EQ(r.state, "cancelled") << r.error_code << ": " << r.error_message;
  pool().stop(5);
  expect_scratch_clean();
}

TEST_F(ChildPoolTest, ChildRunOverItsTimeLimitEndsTimedOut) {
  start(child_config());
  const RunRow r = run_over_time_limit();
  EXPECT_EQ(r.state, "timed_out") << r.error_code << ": " << r.error_message;
  EXPECT_EQ(r.error_code, "time_limit");
}

TEST_F(ChildPoolTest, RunOverTheMemoryLimitFailsWithMemoryLimit) {
  if (kSanitizedEngine)
    GTEST_SKIP() << "an AddressSanitizer engine cannot start under a 64 MiB RLIMIT_AS";
  auto cfg = child_config();
  cfg.child.memory_limit_bytes = std::size_t(64) << 20;
  start(cfg);
  // 100000 steps with the time series: about 36 MB of columns, then a result document of
  // several hundred MB
  expect_own_failure(run_to_end(engine_run(5, 100000, 1, true)), "memory_limit");
  expect_scratch_clean();
}

TEST_F(ChildPoolTest, EngineThatCannotStartIsRetriedThenFails) {
  start(child_config("/nonexistent/wingbeat"),
        Limits{.max_retries = 1, .backoff_base_s = 0.01, .backoff_max_s = 0.01});
  const RunRow r = run_to_end(engine_run(5, 80));
  EXPECT_EQ(r.state, "failed");
  EXPECT_EQ(r.error_code, "spawn") << r.error_message;
  EXPECT_NE(r.error_message.find("retries"), std::string::npos) << r.error_message;
  EXPECT_EQ(r.retries, 1);
  EXPECT_EQ(r.attempt, 2);
  pool().stop(5);
  EXPECT_EQ(pool().stats().retried.load(), 2);
}

} // namespace
} // namespace wbtest

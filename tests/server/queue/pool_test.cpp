// The worker pool end to end, runs in the worker threads: results and artifacts, time limits,
// cancellation, graceful stop, runs that cannot be run, lost leases and the reaper.
#include "pool_fixture.hpp"

namespace wbtest {
namespace {

TEST_F(PoolTest, SmallRunsSucceedWithSummaryAndArtifacts) {
  start();
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 6; ++i)
    ids.push_back(submit(engine_run(5, 80)));
  for (auto id : ids) {
    const RunRow r = wait_terminal(id);
    expect_succeeded_with_result(r, id);
    EXPECT_EQ(r.attempt, 1);
    EXPECT_EQ(r.lease_owner, "");
    EXPECT_EQ(artifacts_of(w(), id).size(), 1u) << "csv was off";
  }
  pool().stop(5);
  EXPECT_EQ(pool().stats().succeeded.load(), 6);
  EXPECT_EQ(pool().stats().duration_count.load(), 6);
}

TEST_F(PoolTest, LargeArtifactIsStoredAsAFile) {
  start();
  const auto id = submit(engine_run(5, 4000, 1, true));
  const RunRow r = wait_terminal(id);
  expect_succeeded_with_result(r, id);
  const auto arts = artifacts_of(w(), id);
  ASSERT_EQ(arts.size(), 2u);
  const ArtifactRow &csv = arts[1];
  EXPECT_EQ(csv.name, "timeseries.csv");
  EXPECT_EQ(csv.media_type, "text/csv");
  ASSERT_TRUE(csv.file) << "a csv of 4000 rows is larger than the inline limit";
  EXPECT_FALSE(csv.content);
  EXPECT_EQ(*csv.file, std::to_string(id) + "/a1/timeseries.csv");
  EXPECT_GT(artifact_bytes(csv).size(), 64u * 1024);
}

TEST_F(PoolTest, RunOverItsTimeLimitEndsTimedOut) {
  start();
  const RunRow r = run_over_time_limit();
  EXPECT_EQ(r.state, "timed_out") << r.error_code << ": " << r.error_message;
  EXPECT_EQ(r.error_code, "time_limit");
  EXPECT_EQ(r.retries, 0);
  EXPECT_LT(r.progress, 1.0);
}

TEST_F(PoolTest, TimedOutMessageNamesTheLimit) {
  start();
  const RunRow r = run_over_time_limit();
  EXPECT_EQ(r.state, "timed_out");
  EXPECT_NE(r.error_message.find("0.3"), std::string::npos) << r.error_message;
}

TEST_F(PoolTest, CancellingARunningRunEndsCancelled) {
  start();
  const auto id = submit(big_run());
  wait_running(id);
  EXPECT_EQ(q().cancel(id), wb::queue::CancelResult::kRequested);
  const RunRow r = wait_terminal(id);
  EXPECT_EQ(r.state, "cancelled") << r.error_code << ": " << r.error_message;
  EXPECT_EQ(r.error_code, "cancelled");
  EXPECT_EQ(r.retries, 0);
  pool().stop(5);
  EXPECT_EQ(pool().stats().cancelled.load(), 1);
}

TEST_F(PoolTest, StopRequeuesARunningRunWithoutARetry) {
  start();
  const auto id = submit(big_run());
  wait_running(id);
  pool().stop(0);
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "queued");
  EXPECT_EQ(r.retries, 0);
  EXPECT_EQ(r.attempt, 1);
  EXPECT_EQ(r.lease_owner, "");
  EXPECT_FALSE(r.finished_at);
  EXPECT_EQ(pool().busy(), 0);
  // the next boot picks it up
  const Claim c = must_claim(q(), "t2/w0");
  EXPECT_EQ(c.id, id);
  EXPECT_EQ(c.attempt, 2);
}

TEST_F(PoolTest, UnsupportedKindFails) {
  start();
  NewRun run = engine_run(5, 80);
  run.kind = "navier_stokes";
  const RunRow r = run_to_end(run);
  expect_own_failure(r, "unsupported_kind");
  EXPECT_NE(r.error_message.find("navier_stokes"), std::string::npos) << r.error_message;
}

TEST_F(PoolTest, InvalidResolvedSpecFails) {
  start();
  NewRun run = engine_run(5, 80);
  auto resolved = wb::Json::parse(run.resolved_json);
  resolved["simulation"]["blades"] = 0;
  run.resolved_json = resolved.dump();
  const RunRow r = run_to_end(run);
  expect_own_failure(r, "invalid_spec");
  EXPECT_NE(r.error_message.find("/simulation/blades"), std::string::npos) << r.error_message;
}

TEST_F(PoolTest, UnparsableResolvedSpecFailsAsInvalidSpec) {
  start();
  NewRun run = engine_run(5, 80);
  run.resolved_json = R"({"preset": "blowfly-lehmann", )";
  // the child executor's engine reports this as invalid input (exit 2): the same code here
  expect_own_failure(run_to_end(run), "invalid_spec");
}

TEST_F(PoolTest, RunWhoseLeaseWasTakenIsDropped) {
  start();
  const auto id = submit(big_run());
  wait_running(id);
  // another owner took the run over (as after a reap and a re-claim elsewhere)
  exec_sql(w(), "UPDATE runs SET lease_owner='elsewhere/w0' WHERE id=" + std::to_string(id));
  wait_until([&] { return pool().stats().lost.load() == 1; }, "the pool saw the lost lease");
  wait_until([&] { return pool().busy() == 0; }, "the worker let the run go");
  // stopped when the heartbeat found the lease gone, not run to its end (a run that ends is
  // observed in the duration histogram, a dropped one is not)
  EXPECT_EQ(pool().stats().duration_count.load(), 0);
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "running") << "the stale worker wrote an outcome";
  EXPECT_EQ(r.lease_owner, "elsewhere/w0");
  EXPECT_EQ(artifacts_of(w(), id).size(), 0u);
}

TEST_F(PoolTest, ReaperRetriesARunLeftByADeadWorker) {
  auto cfg = config();
  cfg.reap_s = 0.05;
  Limits limits;
  limits.lease_s = 0.5;
  limits.backoff_base_s = 0.05;
  // a worker of another process claimed the run and died (no heartbeat); the pool only starts
  // once it is claimed so that the dead worker's claim comes first
  open(limits);
  const auto id = submit(engine_run(5, 80));
  ASSERT_EQ(must_claim(q(), "dead/w0").id, id);
  start_pool(cfg);
  const RunRow r = wait_terminal(id);
  expect_succeeded_with_result(r, id);
  EXPECT_EQ(r.attempt, 2);
  EXPECT_EQ(r.retries, 1);
}

} // namespace
} // namespace wbtest

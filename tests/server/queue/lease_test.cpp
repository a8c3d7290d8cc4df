// Leases: heartbeats renew them, the reaper moves expired ones to retry_wait, a restart
// reclaims the runs of older boots, and every write of a worker is fenced by (owner, attempt).
#include "queue_fixture.hpp"

#include <algorithm>

namespace wbtest {
namespace {

using wb::store::now_ms;

constexpr double kShortLease = 0.2;

class LeaseTest : public QueueTest {
protected:
  // lets the lease of a claim run out (no heartbeat) and reaps it; returns the reaped count
  int expire_and_reap() {
    sleep_s(q().limits().lease_s + 0.15);
    return q().reap();
  }
  // expires the lease of `c` and claims the run again as `owner` once its backoff is over
  Claim reclaim_as(const Claim &c, const std::string &owner) {
    EXPECT_EQ(expire_and_reap(), 1);
    sleep_until_ms(row(c.id).run_after);
    return must_claim(q(), owner);
  }
};

TEST_F(LeaseTest, ExpiredLeaseGoesToRetryWaitThenIsClaimedAgain) {
  open(Limits{.lease_s = kShortLease, .backoff_base_s = 0.5});
  const auto id = submit();
  const Claim c = must_claim(q(), "bootA/w0");
  EXPECT_EQ(c.attempt, 1);
  EXPECT_EQ(expire_and_reap(), 1);
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "retry_wait");
  EXPECT_EQ(r.retries, 1);
  EXPECT_EQ(r.attempt, 1);
  EXPECT_EQ(r.lease_owner, "");
  EXPECT_FALSE(r.lease_expires);
  EXPECT_EQ(r.error_code, "lease_expired");
  EXPECT_GT(r.run_after, now_ms()) << "the retry is due at once: no backoff";
  EXPECT_FALSE(q().claim("bootA/w1")) << "claimed before its backoff was over";
  EXPECT_EQ(q().reap(), 0) << "a retry_wait row was reaped again";

  sleep_until_ms(r.run_after);
  const Claim again = must_claim(q(), "bootA/w1");
  EXPECT_EQ(again.id, id);
  EXPECT_EQ(again.attempt, 2);
  const RunRow r2 = row(id);
  EXPECT_EQ(r2.state, "running");
  EXPECT_EQ(r2.lease_owner, "bootA/w1");
  EXPECT_EQ(r2.retries, 1);
}

TEST_F(LeaseTest, FreshLeaseIsNotReaped) {
  open(Limits{.lease_s = 30});
  const auto id = submit();
  must_claim(q(), "bootA/w0");
  EXPECT_EQ(q().reap(), 0);
  EXPECT_EQ(row(id).state, "running");
}

TEST_F(LeaseTest, HeartbeatRenewsTheLeaseAndRecordsProgress) {
  open(Limits{.lease_s = 30});
  const auto id = submit();
  const Claim c = must_claim(q(), "bootA/w0");
  const RunRow before = row(id);
  sleep_s(0.02);
  const auto t = now_ms();
  const auto res = q().heartbeat({beat_of(c, 0.25, "cycle 1 of 4")});
  EXPECT_TRUE(res.lost.empty());
  EXPECT_TRUE(res.cancel_requested.empty());
  const RunRow after = row(id);
  ASSERT_TRUE(before.lease_expires && after.lease_expires && after.heartbeat_at);
  EXPECT_GT(*after.lease_expires, *before.lease_expires);
  EXPECT_GE(*after.lease_expires, t + 30000);
  EXPECT_GE(*after.heartbeat_at, t);
  EXPECT_DOUBLE_EQ(after.progress, 0.25);
  EXPECT_EQ(after.progress_message, "cycle 1 of 4");
  EXPECT_GT(after.version, before.version);

  q().heartbeat({beat_of(c, 7.0, "over")});
  EXPECT_DOUBLE_EQ(row(id).progress, 1.0) << "progress is clamped to 0..1";
}

TEST_F(LeaseTest, ReclaimOtherBootsTakesEveryRunButThisBoots) {
  open(Limits{.lease_s = 30, .backoff_base_s = 60});
  const auto a = submit(), b = submit(), bb = submit(), queued = submit();
  EXPECT_EQ(must_claim(q(), "bootA/w0").id, a);
  EXPECT_EQ(must_claim(q(), "bootB/w0").id, b);
  EXPECT_EQ(must_claim(q(), "bootBB/w0").id, bb); // "bootB" is only a prefix of this boot
  EXPECT_EQ(q().reclaim_other_boots("bootB"), 2);
  for (auto id : {a, bb}) {
    const RunRow r = row(id);
    EXPECT_EQ(r.state, "retry_wait") << "run " << id;
    EXPECT_EQ(r.retries, 1);
    EXPECT_EQ(r.error_code, "server_restart");
    EXPECT_EQ(r.lease_owner, "");
  }
  const RunRow own = row(b);
  EXPECT_EQ(own.state, "running");
  EXPECT_EQ(own.lease_owner, "bootB/w0");
  EXPECT_EQ(own.retries, 0);
  EXPECT_EQ(row(queued).state, "queued");
  EXPECT_EQ(q().reclaim_other_boots("bootB"), 0);
}

TEST_F(LeaseTest, StaleOwnerIsFencedOutAfterTheRunWasReclaimed) {
  open(Limits{.lease_s = kShortLease, .backoff_base_s = 0.01});
  const auto id = submit();
  const Claim old = must_claim(q(), "bootA/w0");
  const Claim now = reclaim_as(old, "bootB/w0");
  ASSERT_EQ(now.id, id);
  ASSERT_EQ(now.attempt, 2);
  const RunRow before = row(id);

  // the old owner's outcome, with an artifact, is refused and changes nothing
  Finish stale = finish_of(old, "succeeded");
  stale.artifacts.push_back({"result.json", "application/json", "00", 2, std::nullopt, "{}"});
  EXPECT_FALSE(q().finish(stale));
  const auto hb = q().heartbeat({beat_of(old, 0.9, "stale")});
  EXPECT_EQ(hb.lost, std::vector<std::int64_t>{id});
  wb::queue::Beat wrong_attempt = beat_of(now);
  wrong_attempt.attempt = old.attempt; // the current owner's name with the old attempt
  EXPECT_EQ(q().heartbeat({wrong_attempt}).lost, std::vector<std::int64_t>{id});
  EXPECT_FALSE(q().retry_later(old, "io", "stale retry"));
  EXPECT_FALSE(q().requeue(old));
  const RunRow after = row(id);
  EXPECT_EQ(after.state, "running");
  EXPECT_EQ(after.lease_owner, "bootB/w0");
  EXPECT_EQ(after.attempt, 2);
  EXPECT_EQ(after.version, before.version);
  EXPECT_EQ(after.lease_expires, before.lease_expires);
  EXPECT_EQ(after.progress_message, before.progress_message);
  EXPECT_EQ(scalar(w(), "SELECT COUNT(*) FROM artifacts"), 0);

  // the current owner with a wrong attempt number is refused too
  for (int attempt : {1, 3}) {
    Finish f = finish_of(now, "succeeded");
    f.attempt = attempt;
    EXPECT_FALSE(q().finish(f)) << "attempt " << attempt;
  }
  Finish wrong_owner = finish_of(now, "succeeded");
  wrong_owner.owner = "bootA/w0";
  EXPECT_FALSE(q().finish(wrong_owner));
  EXPECT_EQ(row(id).version, before.version);

  // the right (owner, attempt) is accepted once
  EXPECT_TRUE(q().finish(finish_of(now, "succeeded")));
  EXPECT_EQ(row(id).state, "succeeded");
  EXPECT_FALSE(q().finish(finish_of(now, "failed"))) << "a finished run was finished again";
  EXPECT_EQ(row(id).state, "succeeded");
}

TEST_F(LeaseTest, LostFinishStillClaimsTheNextRun) {
  open(Limits{.lease_s = kShortLease, .backoff_base_s = 0.01});
  const auto id = submit();
  const Claim old = must_claim(q(), "bootA/w0");
  const Claim now = reclaim_as(old, "bootB/w0");
  const auto next = submit();
  const auto fc = q().finish_and_claim(finish_of(old, "succeeded"), "bootA/w0");
  EXPECT_FALSE(fc.finished);
  ASSERT_TRUE(fc.next);
  EXPECT_EQ(fc.next->id, next);
  EXPECT_EQ(row(id).state, "running");
  EXPECT_EQ(row(id).lease_owner, now.owner);
}

TEST_F(LeaseTest, FinishRecordsStateResultAndArtifacts) {
  open();
  const auto id = submit();
  const Claim c = must_claim(q(), "boot/w0");
  Finish f = finish_of(c, "succeeded");
  f.result_json = R"({"summary":{"lift_N":1}})";
  f.artifacts.push_back({"result.json", "application/json", "ab", 2, std::nullopt, "{}"});
  f.artifacts.push_back({"timeseries.csv", "text/csv", "cd", 10, "1/a1/timeseries.csv", {}});
  ASSERT_TRUE(q().finish(f));
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "succeeded");
  EXPECT_DOUBLE_EQ(r.progress, 1.0);
  EXPECT_EQ(r.summary_json, f.summary_json);
  EXPECT_EQ(r.result_json, f.result_json);
  EXPECT_EQ(r.lease_owner, "");
  EXPECT_TRUE(r.finished_at);
  EXPECT_EQ(scalar(w(), "SELECT COUNT(*) FROM artifacts WHERE run_id=" + std::to_string(id) +
                            " AND ((name='result.json' AND content IS NOT NULL AND file IS NULL) "
                            "OR (name='timeseries.csv' AND file='1/a1/timeseries.csv' AND "
                            "content IS NULL))"),
            2);
}

} // namespace
} // namespace wbtest

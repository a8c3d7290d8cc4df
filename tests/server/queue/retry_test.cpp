// Infrastructure retries: retry_wait with exponential backoff (base * 2^retries so far, capped,
// +-25 % jitter), failed once the retries are used up.
#include "queue_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace wbtest {
namespace {

using wb::store::now_ms;

// when a retry was asked (between t0 and t1, ms) and the run_after it got
struct Retried {
  std::int64_t t0, t1, run_after;
};

// run_after is the call's time plus the nominal delay +-25 % jitter
void expect_delay(const Retried &r, double nominal_s, const std::string &what) {
  EXPECT_GE(r.run_after, r.t0 + static_cast<std::int64_t>(std::floor(750 * nominal_s)) - 1)
      << what << ": nominal " << nominal_s << " s, got " << r.run_after - r.t0 << " ms";
  EXPECT_LE(r.run_after, r.t1 + static_cast<std::int64_t>(std::ceil(1250 * nominal_s)) + 1)
      << what << ": nominal " << nominal_s << " s, got " << r.run_after - r.t0 << " ms";
}

class RetryTest : public QueueTest {
protected:
  // claims run `id` (made due first) and sends it to retry_later
  Retried retry_once(std::int64_t id) {
    make_due(w(), id);
    const Claim c = must_claim(q(), "boot/w0");
    EXPECT_EQ(c.id, id);
    const auto t0 = now_ms();
    EXPECT_TRUE(q().retry_later(c, "io", "disk unavailable"));
    const auto t1 = now_ms();
    return {t0, t1, row(id).run_after};
  }
};

TEST_F(RetryTest, BackoffDoublesPerRetryWithinJitter) {
  constexpr double kBase = 0.4;
  open(Limits{.max_retries = 10, .backoff_base_s = kBase, .backoff_max_s = 1000});
  const auto id = submit();
  for (int retries = 0; retries < 3; ++retries) {
    const double nominal = kBase * std::pow(2.0, retries);
    const Retried t = retry_once(id);
    const RunRow r = row(id);
    EXPECT_EQ(r.state, "retry_wait");
    EXPECT_EQ(r.retries, retries + 1);
    EXPECT_EQ(r.error_code, "io");
    EXPECT_EQ(r.error_message, "disk unavailable");
    expect_delay(t, nominal, "retry " + std::to_string(retries + 1));
  }
}

TEST_F(RetryTest, BackoffIsCappedAtBackoffMax) {
  open(Limits{.max_retries = 10, .backoff_base_s = 0.4, .backoff_max_s = 1.0});
  const auto id = submit();
  // nominal delays 0.4, 0.8, then 1.6 and 3.2 capped at 1.0
  for (double nominal : {0.4, 0.8, 1.0, 1.0}) {
    expect_delay(retry_once(id), nominal, "capped backoff");
  }
  EXPECT_EQ(row(id).retries, 4);
}

TEST_F(RetryTest, BackoffHasJitter) {
  open(Limits{.max_retries = 10, .backoff_base_s = 10, .backoff_max_s = 60});
  std::set<std::int64_t> delays;
  for (int i = 0; i < 12; ++i) {
    const auto id = submit();
    const Retried t = retry_once(id);
    expect_delay(t, 10, "run " + std::to_string(id));
    delays.insert((t.run_after - t.t0) / 100); // 100 ms steps: call times are not jitter
  }
  EXPECT_GE(delays.size(), 3u) << "12 retries with +-25 % jitter of 10 s got the same delay";
}

TEST_F(RetryTest, RetriesUsedUpEndFailedWithTheReason) {
  open(Limits{.max_retries = 2, .backoff_base_s = 0.01});
  const auto id = submit();
  for (int i = 0; i < 2; ++i) {
    retry_once(id);
    EXPECT_EQ(row(id).state, "retry_wait");
  }
  make_due(w(), id);
  const Claim last = must_claim(q(), "boot/w0");
  EXPECT_EQ(last.attempt, 3);
  EXPECT_TRUE(q().retry_later(last, "io", "disk unavailable"));
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "failed");
  EXPECT_EQ(r.retries, 2);
  EXPECT_EQ(r.error_code, "io");
  EXPECT_NE(r.error_message.find("disk unavailable"), std::string::npos) << r.error_message;
  EXPECT_NE(r.error_message.find("retries"), std::string::npos) << r.error_message;
  EXPECT_TRUE(r.finished_at);
  EXPECT_EQ(r.lease_owner, "");
  make_due(w(), id);
  EXPECT_FALSE(q().claim("boot/w0")) << "a failed run was claimed";
}

TEST_F(RetryTest, LostLeaseWithoutRetriesLeftEndsFailed) {
  open(Limits{.max_retries = 0});
  const auto id = submit();
  must_claim(q(), "old/w0");
  EXPECT_EQ(q().reclaim_other_boots("new"), 1);
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "failed");
  EXPECT_EQ(r.error_code, "server_restart");
  EXPECT_NE(r.error_message.find("retries"), std::string::npos) << r.error_message;
}

TEST_F(RetryTest, RequeueDoesNotCountARetry) {
  open();
  const auto id = submit();
  const Claim c = must_claim(q(), "boot/w0");
  EXPECT_TRUE(q().requeue(c));
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "queued");
  EXPECT_EQ(r.retries, 0);
  EXPECT_EQ(r.lease_owner, "");
  const Claim again = must_claim(q(), "boot/w1");
  EXPECT_EQ(again.id, id);
  EXPECT_EQ(again.attempt, 2);
}

} // namespace
} // namespace wbtest

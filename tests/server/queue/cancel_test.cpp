// Cancellation in every state: queued and retry_wait runs end at once, a running run gets
// cancel_requested (relayed by the hook and the heartbeat), finished runs are left alone.
#include "queue_fixture.hpp"

#include <mutex>

namespace wbtest {
namespace {

using wb::queue::CancelResult;

class CancelTest : public QueueTest {
protected:
  void SetUp() override {
    open(Limits{.lease_s = 30, .backoff_base_s = 60});
    q().on_cancel_requested([this](std::int64_t id) {
      std::lock_guard lk(mu_);
      hooked_.push_back(id);
    });
  }
  std::vector<std::int64_t> hooked() {
    std::lock_guard lk(mu_);
    return hooked_;
  }
  void expect_cancelled(std::int64_t id) {
    const RunRow r = row(id);
    EXPECT_EQ(r.state, "cancelled");
    EXPECT_TRUE(r.cancel_requested);
    EXPECT_TRUE(r.finished_at);
    EXPECT_EQ(r.error_code, "cancelled");
    EXPECT_EQ(r.lease_owner, "");
  }
  // a run claimed by boot/w0 whose cancel was requested
  Claim running_with_cancel_requested() {
    submit();
    const Claim c = must_claim(q(), "boot/w0");
    EXPECT_EQ(q().cancel(c.id), CancelResult::kRequested);
    return c;
  }

  std::mutex mu_;
  std::vector<std::int64_t> hooked_;
};

TEST_F(CancelTest, QueuedRunIsCancelledAndNeverClaimed) {
  const auto id = submit(), other = submit();
  EXPECT_EQ(q().cancel(id), CancelResult::kCancelled);
  expect_cancelled(id);
  EXPECT_TRUE(hooked().empty()) << "the hook is for running runs";
  EXPECT_EQ(must_claim(q(), "boot/w0").id, other);
  EXPECT_FALSE(q().claim("boot/w0")) << "a cancelled run was claimed";
  EXPECT_EQ(q().cancel(id), CancelResult::kCancelled) << "cancel is idempotent";
}

TEST_F(CancelTest, RetryWaitRunIsCancelledAndNeverClaimed) {
  const auto id = submit();
  const Claim c = must_claim(q(), "boot/w0");
  ASSERT_TRUE(q().retry_later(c, "io", "disk"));
  ASSERT_EQ(row(id).state, "retry_wait");
  EXPECT_EQ(q().cancel(id), CancelResult::kCancelled);
  expect_cancelled(id);
  make_due(w(), id);
  EXPECT_FALSE(q().claim("boot/w0")) << "a cancelled run was claimed";
}

TEST_F(CancelTest, RunningRunGetsCancelRequested) {
  const auto id = submit();
  const Claim c = must_claim(q(), "boot/w0");
  EXPECT_EQ(q().cancel(id), CancelResult::kRequested);
  const RunRow r = row(id);
  EXPECT_EQ(r.state, "running");
  EXPECT_TRUE(r.cancel_requested);
  EXPECT_EQ(r.lease_owner, "boot/w0");
  EXPECT_EQ(hooked(), std::vector<std::int64_t>{id});
  const auto hb = q().heartbeat({beat_of(c)});
  EXPECT_EQ(hb.cancel_requested, std::vector<std::int64_t>{id});
  EXPECT_TRUE(hb.lost.empty());
  EXPECT_EQ(q().cancel(id), CancelResult::kRequested) << "asking again while it runs";

  // the worker honours it
  EXPECT_TRUE(q().finish(finish_of(c, "cancelled")));
  expect_cancelled(id);
  EXPECT_EQ(q().cancel(id), CancelResult::kCancelled) << "cancel is idempotent";
}

TEST_F(CancelTest, HeartbeatReportsOnlyTheRunsWithACancel) {
  submit();
  submit();
  const Claim a = must_claim(q(), "boot/w0"), b = must_claim(q(), "boot/w1");
  EXPECT_EQ(q().cancel(b.id), CancelResult::kRequested);
  const auto hb = q().heartbeat({beat_of(a), beat_of(b)});
  EXPECT_EQ(hb.cancel_requested, std::vector<std::int64_t>{b.id});
  EXPECT_TRUE(hb.lost.empty());
}

TEST_F(CancelTest, LostLeaseOfARunWithCancelRequestedEndsCancelled) {
  const Claim c = running_with_cancel_requested();
  EXPECT_EQ(q().reclaim_other_boots("newboot"), 1);
  expect_cancelled(c.id);
  EXPECT_EQ(row(c.id).retries, 0) << "a cancelled run is not retried";
}

TEST_F(CancelTest, RetryOfARunWithCancelRequestedEndsCancelled) {
  const Claim c = running_with_cancel_requested();
  EXPECT_TRUE(q().retry_later(c, "io", "disk"));
  expect_cancelled(c.id);
}

TEST_F(CancelTest, RequeueOfARunWithCancelRequestedEndsCancelled) {
  const Claim c = running_with_cancel_requested();
  EXPECT_TRUE(q().requeue(c));
  expect_cancelled(c.id);
}

TEST_F(CancelTest, UnknownRunIsNotFound) {
  EXPECT_EQ(q().cancel(424242), CancelResult::kNotFound);
  EXPECT_TRUE(hooked().empty());
}

class CancelFinishedTest : public CancelTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(CancelFinishedTest, FinishedRunIsLeftAlone) {
  const auto id = submit();
  ASSERT_TRUE(q().finish(finish_of(must_claim(q(), "boot/w0"), GetParam())));
  const RunRow before = row(id);
  EXPECT_EQ(q().cancel(id), CancelResult::kFinished);
  const RunRow after = row(id);
  EXPECT_EQ(after.state, GetParam());
  EXPECT_FALSE(after.cancel_requested);
  EXPECT_EQ(after.version, before.version);
  EXPECT_TRUE(hooked().empty());
}

INSTANTIATE_TEST_SUITE_P(States, CancelFinishedTest,
                         ::testing::Values("succeeded", "failed", "timed_out"));

} // namespace
} // namespace wbtest

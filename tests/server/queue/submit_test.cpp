// Submission: idempotency keys (duplicate, conflict), the queue limit, sweeps all or nothing,
// and the change notification that wakes idle workers and long polls.
#include "queue_fixture.hpp"

namespace wbtest {
namespace {

using wb::queue::SubmitResult;

std::int64_t run_count(Writer &w) { return scalar(w, "SELECT COUNT(*) FROM runs"); }

std::vector<NewRun> members(int n) {
  std::vector<NewRun> m;
  for (int i = 0; i < n; ++i) {
    NewRun r = opaque_run("member-" + std::to_string(i), "key-" + std::to_string(i));
    r.sweep_index = i;
    r.params_json = R"({"/simulation/blades":)" + std::to_string(5 + i) + "}";
    m.push_back(std::move(r));
  }
  return m;
}

TEST_F(QueueTest, SameKeyAndHashIsADuplicateOfTheFirstRun) {
  open();
  const auto first = q().submit(opaque_run("h1", "key-1"));
  ASSERT_EQ(first.status, SubmitResult::kCreated);
  EXPECT_GT(first.id, 0);
  const auto again = q().submit(opaque_run("h1", "key-1"));
  EXPECT_EQ(again.status, SubmitResult::kDuplicate);
  EXPECT_EQ(again.id, first.id);
  EXPECT_EQ(run_count(w()), 1);
  EXPECT_EQ(row(first.id).idempotency_key, "key-1");

  // still a duplicate once the first run has finished
  ASSERT_TRUE(q().finish(finish_of(must_claim(q(), "boot/w0"), "succeeded")));
  const auto later = q().submit(opaque_run("h1", "key-1"));
  EXPECT_EQ(later.status, SubmitResult::kDuplicate);
  EXPECT_EQ(later.id, first.id);
  EXPECT_EQ(run_count(w()), 1);
}

TEST_F(QueueTest, SameKeyWithAnotherHashIsAConflict) {
  open();
  const auto first = q().submit(opaque_run("h1", "key-1"));
  const auto other = q().submit(opaque_run("h2", "key-1"));
  EXPECT_EQ(other.status, SubmitResult::kConflict);
  EXPECT_EQ(other.id, first.id);
  EXPECT_EQ(run_count(w()), 1);
  const auto fresh = q().submit(opaque_run("h2", "key-2"));
  EXPECT_EQ(fresh.status, SubmitResult::kCreated);
  EXPECT_NE(fresh.id, first.id);
}

TEST_F(QueueTest, RunsWithoutKeyAreNeverDuplicates) {
  open();
  const auto a = q().submit(opaque_run("h1")), b = q().submit(opaque_run("h1"));
  EXPECT_EQ(a.status, SubmitResult::kCreated);
  EXPECT_EQ(b.status, SubmitResult::kCreated);
  EXPECT_NE(a.id, b.id);
  EXPECT_EQ(run_count(w()), 2);
}

TEST_F(QueueTest, FullQueueRefusesNewRuns) {
  open(Limits{.max_queued = 3});
  for (int i = 0; i < 3; ++i)
    submit(opaque_run("h", "key-" + std::to_string(i)));
  const auto full = q().submit(opaque_run("h", "key-3"));
  EXPECT_EQ(full.status, SubmitResult::kQueueFull);
  EXPECT_EQ(run_count(w()), 3);
  // a repeated submission is answered from the earlier run even when the queue is full
  const auto dup = q().submit(opaque_run("h", "key-0"));
  EXPECT_EQ(dup.status, SubmitResult::kDuplicate);

  // running runs do not count against the limit; retry_wait runs do
  const Claim c = must_claim(q(), "boot/w0");
  EXPECT_EQ(q().submit(opaque_run("h", "key-3")).status, SubmitResult::kCreated);
  ASSERT_TRUE(q().retry_later(c, "io", "disk"));
  EXPECT_EQ(q().submit(opaque_run("h", "key-4")).status, SubmitResult::kQueueFull);
  EXPECT_EQ(run_count(w()), 4);
}

TEST_F(QueueTest, SweepIsAllOrNothing) {
  open(Limits{.max_queued = 5});
  for (int i = 0; i < 3; ++i)
    submit();
  const auto refused = q().submit_sweep("grid", "{}", "[]", members(3));
  EXPECT_TRUE(refused.queue_full);
  EXPECT_TRUE(refused.run_ids.empty());
  EXPECT_EQ(run_count(w()), 3) << "part of a refused sweep was queued";
  EXPECT_EQ(scalar(w(), "SELECT COUNT(*) FROM sweeps"), 0);

  const auto ok = q().submit_sweep("zip", R"({"preset":"blowfly-lehmann"})", "[]", members(2));
  EXPECT_FALSE(ok.queue_full);
  ASSERT_EQ(ok.run_ids.size(), 2u);
  EXPECT_EQ(run_count(w()), 5);
  EXPECT_EQ(scalar(w(), "SELECT size FROM sweeps WHERE id=" + std::to_string(ok.sweep_id)), 2);
  for (int i = 0; i < 2; ++i) {
    const RunRow r = row(ok.run_ids[static_cast<std::size_t>(i)]);
    EXPECT_EQ(r.state, "queued");
    EXPECT_EQ(r.sweep_id, ok.sweep_id);
    EXPECT_EQ(r.sweep_index, i);
    EXPECT_EQ(r.params_json, members(2)[static_cast<std::size_t>(i)].params_json);
    EXPECT_FALSE(r.idempotency_key) << "sweep members carry no idempotency key";
  }
  EXPECT_EQ(scalar(w(), "SELECT COUNT(*) FROM sweeps"), 1);
}

TEST_F(QueueTest, SubmitWakesWaiters) {
  open();
  const auto seen = q().change_count();
  EXPECT_FALSE(q().wait_for_change(seen, 20));
  std::thread submitter([&] {
    sleep_s(0.05);
    submit();
  });
  EXPECT_TRUE(q().wait_for_change(seen, 30000));
  submitter.join();
  EXPECT_NE(q().change_count(), seen);
}

} // namespace
} // namespace wbtest

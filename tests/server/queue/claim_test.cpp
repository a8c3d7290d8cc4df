// Claim exclusivity: threads sharing one queue, and processes each with their own writer
// connection on the same file, drain a queue; every job is claimed exactly once.
#include "queue_fixture.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace wbtest {
namespace {

constexpr int kJobs = 2000;

// claims until the queue is empty, finishing each job in the same transaction as the next
// claim; returns the (id, attempt) of every claim. `work` is slept per job, as a worker would
// spend it running the job: it gives the other claimers their turn even on a loaded machine
std::vector<std::pair<std::int64_t, int>> drain(JobQueue &q, const std::string &owner,
                                                std::chrono::microseconds work = {}) {
  std::vector<std::pair<std::int64_t, int>> claimed;
  std::optional<Finish> done;
  for (;;) {
    if (done && work.count() > 0)
      std::this_thread::sleep_for(work);
    auto fc = q.finish_and_claim(done, owner);
    if (done && !fc.finished)
      throw std::runtime_error("a finish of " + owner + " was refused");
    if (!fc.next)
      return claimed;
    claimed.emplace_back(fc.next->id, fc.next->attempt);
    done = finish_of(*fc.next, "succeeded");
  }
}

// every seeded id claimed exactly once, at attempt 1
void expect_each_claimed_once(const std::vector<std::int64_t> &seeded,
                              const std::vector<std::pair<std::int64_t, int>> &claimed) {
  std::map<std::int64_t, int> times;
  for (const auto &[id, attempt] : claimed) {
    ++times[id];
    EXPECT_EQ(attempt, 1) << "run " << id;
  }
  int twice = 0;
  for (const auto &[id, n] : times)
    twice += n > 1 ? 1 : 0;
  EXPECT_EQ(twice, 0) << "runs claimed more than once";
  EXPECT_EQ(claimed.size(), seeded.size());
  for (auto id : seeded)
    EXPECT_EQ(times.count(id), 1u) << "run " << id << " was never claimed";
}

// the database agrees: every run succeeded at its first attempt, no lease left
void expect_all_succeeded_once(Writer &w) {
  EXPECT_EQ(scalar(w, "SELECT COUNT(*) FROM runs"), kJobs);
  EXPECT_EQ(scalar(w, "SELECT COUNT(*) FROM runs WHERE state='succeeded' AND attempt=1 AND "
                      "lease_owner IS NULL"),
            kJobs);
  EXPECT_EQ(scalar(w, "SELECT MAX(attempt) FROM runs"), 1);
}

TEST_F(QueueTest, ThreadsSharingOneQueueClaimEachJobOnce) {
  open();
  const auto seeded = seed(q(), kJobs);
  ASSERT_EQ(seeded.size(), static_cast<std::size_t>(kJobs));
  constexpr int kThreads = 4;
  std::vector<std::vector<std::pair<std::int64_t, int>>> per_thread(kThreads);
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      try {
        per_thread[static_cast<std::size_t>(t)] = drain(q(), "boot/w" + std::to_string(t));
      } catch (const std::exception &e) {
        errors[static_cast<std::size_t>(t)] = e.what();
      }
    });
  for (auto &t : threads)
    t.join();
  std::vector<std::pair<std::int64_t, int>> all;
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(errors[static_cast<std::size_t>(t)], "") << "thread " << t;
    const auto &v = per_thread[static_cast<std::size_t>(t)];
    all.insert(all.end(), v.begin(), v.end());
  }
  expect_each_claimed_once(seeded, all);
  expect_all_succeeded_once(w());
}

// child process body: its own writer and queue on the file, waits for the start signal, drains
// and writes "id attempt" lines; returns the exit status
int drain_in_child(const std::string &db_path, const std::string &owner, int start_fd,
                   const std::string &out_path) {
  try {
    Writer w(db_path);
    JobQueue q(w, Limits{});
    char go = 0;
    if (::read(start_fd, &go, 1) < 0)
      return 3;
    const auto claimed = drain(q, owner, std::chrono::microseconds(100));
    std::ofstream out(out_path);
    for (const auto &[id, attempt] : claimed)
      out << id << ' ' << attempt << '\n';
    out.close();
    return out ? 0 : 4;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "child %s: %s\n", owner.c_str(), e.what());
    return 2;
  }
}

TEST(ClaimProcesses, ProcessesOnOneFileClaimEachJobOnce) {
  QueueDb db;
  std::vector<std::int64_t> seeded;
  {
    // seeded and closed before fork: no connection (and no writer thread) crosses fork()
    Writer w(db.path);
    JobQueue q(w, Limits{});
    seeded = seed(q, kJobs);
  }
  ASSERT_EQ(seeded.size(), static_cast<std::size_t>(kJobs));
  constexpr int kProcs = 4;
  int start[2];
  ASSERT_EQ(::pipe(start), 0);
  std::vector<pid_t> pids;
  std::vector<std::string> outs;
  for (int p = 0; p < kProcs; ++p) {
    outs.push_back((db.dir.path / ("claims-" + std::to_string(p) + ".txt")).string());
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(start[1]);
      ::_exit(drain_in_child(db.path, "proc" + std::to_string(p) + "/w0", start[0], outs.back()));
    }
    ASSERT_GT(pid, 0);
    pids.push_back(pid);
  }
  // closing the write end wakes every child at once (read returns 0): they contend together
  ::close(start[0]);
  ::close(start[1]);
  for (auto pid : pids) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  }
  std::vector<std::pair<std::int64_t, int>> all;
  int children_with_claims = 0;
  for (const auto &path : outs) {
    std::ifstream in(path);
    std::int64_t id = 0;
    int attempt = 0, n = 0;
    while (in >> id >> attempt) {
      all.emplace_back(id, attempt);
      ++n;
    }
    children_with_claims += n > 0 ? 1 : 0;
  }
  expect_each_claimed_once(seeded, all);
  EXPECT_GE(children_with_claims, 2) << "the processes did not share the work";
  Writer w(db.path);
  expect_all_succeeded_once(w);
}

TEST_F(QueueTest, ClaimOrderIsPriorityThenSubmission) {
  open();
  NewRun low = opaque_run(), high = opaque_run();
  high.priority = 5;
  const auto a = submit(low), b = submit(high), c = submit(low), d = submit(high);
  std::vector<std::int64_t> order;
  while (auto cl = q().claim("boot/w0"))
    order.push_back(cl->id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{b, d, a, c}));
}

TEST_F(QueueTest, ClaimReturnsTheRunAndMarksItRunning) {
  open(Limits{.lease_s = 30});
  NewRun r = engine_run(5, 80);
  r.time_limit_s = 12.5;
  const auto id = submit(r);
  const auto before = wb::store::now_ms();
  const Claim c = must_claim(q(), "boot/w3");
  EXPECT_EQ(c.id, id);
  EXPECT_EQ(c.attempt, 1);
  EXPECT_EQ(c.owner, "boot/w3");
  EXPECT_EQ(c.kind, "quasi_steady");
  EXPECT_EQ(c.resolved_json, r.resolved_json);
  EXPECT_DOUBLE_EQ(c.time_limit_s, 12.5);
  EXPECT_DOUBLE_EQ(c.work, 800);
  const RunRow row = read_run(w(), id);
  EXPECT_EQ(row.state, "running");
  EXPECT_EQ(row.lease_owner, "boot/w3");
  ASSERT_TRUE(row.lease_expires);
  EXPECT_GE(*row.lease_expires, before + 30000);
  EXPECT_FALSE(q().claim("boot/w4")) << "the only run was handed out twice";
}

} // namespace
} // namespace wbtest

#pragma once
// Shared set-up of the durable-queue tests: a migrated database in a temporary folder, the
// writer and the queue on it, run rows read back through the writer, and run builders (an
// opaque run for queue-only tests, a real resolved spec for runs the pool executes).
#include "queue/job_queue.hpp"
#include "server_process.hpp"
#include "store/db.hpp"
#include "study/spec.hpp"

#include <chrono>
#include <cstdint>
#include <gtest/gtest.h>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace wbtest {

using wb::queue::Claim;
using wb::queue::Finish;
using wb::queue::JobQueue;
using wb::queue::Limits;
using wb::queue::NewRun;
using wb::queue::Writer;
using wb::store::Db;

// a migrated, closed database file in a temporary folder
struct QueueDb {
  TempDir dir{"wbq"};
  std::string path = (dir.path / "wingbeat.db").string();
  QueueDb() {
    Db db(path);
    wb::store::migrate(db);
  }
};

// the columns of one run that the tests look at
struct RunRow {
  bool exists = false;
  std::string state, lease_owner, error_code, error_message, progress_message, summary_json,
      result_json, kind;
  int attempt = 0, retries = 0, max_retries = 0;
  bool cancel_requested = false;
  double progress = 0;
  std::int64_t run_after = 0, version = 0;
  std::optional<std::int64_t> lease_expires, heartbeat_at, finished_at, sweep_id, sweep_index;
  std::optional<std::string> idempotency_key, params_json;
};

inline RunRow read_run(Writer &w, std::int64_t id) {
  return w.run([id](Db &db) {
    auto s = db.prepare(
        "SELECT state, COALESCE(lease_owner,''), COALESCE(error_code,''), "
        "COALESCE(error_message,''), progress_message, COALESCE(summary_json,''), "
        "COALESCE(result_json,''), kind, attempt, retries, max_retries, cancel_requested, "
        "progress, run_after, version, lease_expires, heartbeat_at, finished_at, sweep_id, "
        "sweep_index, idempotency_key, params_json FROM runs WHERE id=?");
    s.bind(1, id);
    RunRow r;
    if (!s.step())
      return r;
    r.exists = true;
    r.state = s.text(0);
    r.lease_owner = s.text(1);
    r.error_code = s.text(2);
    r.error_message = s.text(3);
    r.progress_message = s.text(4);
    r.summary_json = s.text(5);
    r.result_json = s.text(6);
    r.kind = s.text(7);
    r.attempt = static_cast<int>(s.i64(8));
    r.retries = static_cast<int>(s.i64(9));
    r.max_retries = static_cast<int>(s.i64(10));
    r.cancel_requested = s.i64(11) != 0;
    r.progress = s.real(12);
    r.run_after = s.i64(13);
    r.version = s.i64(14);
    r.lease_expires = s.opt_i64(15);
    r.heartbeat_at = s.opt_i64(16);
    r.finished_at = s.opt_i64(17);
    r.sweep_id = s.opt_i64(18);
    r.sweep_index = s.opt_i64(19);
    r.idempotency_key = s.opt_text(20);
    r.params_json = s.opt_text(21);
    return r;
  });
}

// first column of the first row of a query (a COUNT, MAX, ...)
inline std::int64_t scalar(Writer &w, const std::string &sql) {
  return w.run([&sql](Db &db) {
    auto s = db.prepare(sql);
    return s.step() ? s.i64(0) : std::int64_t{-1};
  });
}

// a statement run through the writer (test-only changes such as moving run_after)
inline void exec_sql(Writer &w, const std::string &sql) {
  w.run([&sql](Db &db) { db.exec(sql); });
}

// makes a retry_wait run due now, without waiting for its backoff
inline void make_due(Writer &w, std::int64_t id) {
  exec_sql(w, "UPDATE runs SET run_after=0 WHERE id=" + std::to_string(id));
}

// a run the queue treats as opaque (never executed)
inline NewRun opaque_run(const std::string &hash = "hash-0",
                         std::optional<std::string> key = std::nullopt) {
  NewRun r;
  r.spec_json = R"({"preset":"blowfly-lehmann"})";
  r.resolved_json = "{}";
  r.spec_hash = hash;
  r.work = 1;
  r.idempotency_key = std::move(key);
  return r;
}

// a real run of the engine: blowfly preset with this resolution
inline NewRun engine_run(int blades, int steps_per_cycle, int cycles = 1, bool series = false) {
  const wb::Json spec = {
      {"preset", "blowfly-lehmann"},
      {"simulation",
       {{"blades", blades}, {"steps_per_cycle", steps_per_cycle}, {"cycles", cycles}}},
      {"output", {{"time_series", series}, {"csv", series}}}};
  NewRun r;
  r.preset = "blowfly-lehmann";
  r.spec_json = spec.dump();
  r.resolved_json = wb::resolve_spec(spec).dump();
  r.spec_hash = "engine-" + std::to_string(blades) + "-" + std::to_string(steps_per_cycle);
  r.work = 2.0 * blades * steps_per_cycle * cycles;
  return r;
}

inline Claim must_claim(JobQueue &q, const std::string &owner) {
  auto c = q.claim(owner);
  if (!c)
    throw std::runtime_error("expected a runnable job for " + owner);
  return *c;
}

inline Finish finish_of(const Claim &c, const std::string &state) {
  Finish f;
  f.id = c.id;
  f.attempt = c.attempt;
  f.owner = c.owner;
  f.state = state;
  if (state != "succeeded") {
    f.error_code = state == "timed_out" ? "time_limit" : state;
    f.error_message = "finished as " + state + " by the test";
  } else {
    f.summary_json = R"({"lift_N":1})";
  }
  return f;
}

inline wb::queue::Beat beat_of(const Claim &c, double progress = 0.5,
                               const std::string &message = "half way") {
  return {c.id, c.attempt, c.owner, progress, message};
}

// n opaque runs in one transaction (a sweep), so that seeding costs one commit
inline std::vector<std::int64_t> seed(JobQueue &q, int n) {
  std::vector<NewRun> members(static_cast<std::size_t>(n), opaque_run());
  for (int i = 0; i < n; ++i)
    members[static_cast<std::size_t>(i)].sweep_index = i;
  auto res = q.submit_sweep("grid", "{}", "[]", std::move(members));
  if (res.queue_full)
    throw std::runtime_error("cannot seed the queue: it is full");
  return res.run_ids;
}

inline void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// sleeps until the wall clock (ms since the epoch) has passed t
inline void sleep_until_ms(std::int64_t t) {
  while (wb::store::now_ms() <= t)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

// the database, its writer and the queue, opened by open() with the test's limits
class QueueTest : public ::testing::Test {
protected:
  void open(const Limits &limits = {}) {
    writer_ = std::make_unique<Writer>(db_.path);
    queue_ = std::make_unique<JobQueue>(*writer_, limits);
  }
  Writer &w() { return *writer_; }
  JobQueue &q() { return *queue_; }
  RunRow row(std::int64_t id) { return read_run(*writer_, id); }
  std::int64_t submit(const NewRun &r = opaque_run()) {
    const auto res = queue_->submit(r);
    EXPECT_EQ(res.status, wb::queue::SubmitResult::kCreated);
    return res.id;
  }

  QueueDb db_;
  std::unique_ptr<Writer> writer_;
  std::unique_ptr<JobQueue> queue_;
};

} // namespace wbtest

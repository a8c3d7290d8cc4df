// HTTP tests that need a busy worker: a server with one worker and room for two waiting runs,
// its worker held by the largest run the engine accepts (the "blocker"). Covers progress of a
// running run, the long poll on an unchanged run (304 after the wait), result before success
// (409), cancel of queued runs (200, idempotent, also without body or Content-Length), 429 with
// Retry-After when the queue is full, the table of an unfinished sweep, cancel of the running
// run (202, then it ends cancelled) and a run over its own time limit (timed_out).
#include "http_support.hpp"

#include <csignal>

namespace wbtest::api {
namespace {

class ApiQueue : public ::testing::Test {
public:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>("wb-http-queue");
    server_ = std::make_unique<ServerProcess>(
        dir_->path / "data",
        std::vector<std::string>{"--workers", "1", "--max-queued", "2", "--drain", "1",
                                 "--max-work", kBlockerMaxWork});
  }
  static void TearDownTestSuite() {
    if (server_) {
      Client c(server_->port());
      stop_blocker(c);
      EXPECT_EQ(server_->signal_and_wait(SIGTERM, 60), 0) << server_->log_text();
    }
    server_.reset();
    dir_.reset();
  }

protected:
  Client client() { return Client(server_->port()); }

  // cancels the blocker if it still runs and waits until it has ended
  static void stop_blocker(Client &c) {
    if (blocker_ > 0 && c.post(run_path(blocker_) + "/cancel", std::string()).status == 202)
      wait_terminal(c, blocker_);
  }

  // the id of a running blocker (a new one when the last has ended)
  std::int64_t running_blocker() {
    Client c = client();
    if (blocker_ < 0 || is_terminal(c.get(run_path(blocker_)).doc()))
      blocker_ = submit(c, blocker_spec());
    json v = wait_for(c, blocker_,
                      [](json x) { return x.value("status", "") == "running" || is_terminal(x); });
    EXPECT_EQ(v.value("status", ""), "running") << v.dump().substr(0, 400);
    return blocker_;
  }
  // a tiny run queued behind the blocker: id and the ETag of its 202
  std::pair<std::int64_t, std::string> queued_run(Client &c) {
    const Reply r = c.post("/v1/runs", tiny_spec());
    EXPECT_EQ(r.status, 202) << r.body;
    EXPECT_EQ(r.doc().value("status", ""), "queued");
    return {r.doc().value("id", -1), r.header("ETag")};
  }
  // cancels a queued run: 200 and the cancelled view
  json cancel_queued(Client &c, std::int64_t id) {
    const Reply r = c.post(run_path(id) + "/cancel", std::string());
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_FALSE(r.header("ETag").empty());
    return r.doc();
  }
  static void expect_cancelled(json v, bool ran) {
    EXPECT_EQ(v.value("status", ""), "cancelled") << v.dump().substr(0, 400);
    EXPECT_EQ(v["cancel_requested"], true);
    ASSERT_TRUE(v["error"].is_object()) << v.dump().substr(0, 400);
    EXPECT_EQ(v["error"]["code"], "cancelled");
    EXPECT_TRUE(v["finished_at"].is_string());
    EXPECT_EQ(v["attempt"], ran ? 1 : 0);
    EXPECT_FALSE(v["links"].contains("result"));
  }

  static inline std::unique_ptr<TempDir> dir_;
  static inline std::unique_ptr<ServerProcess> server_;
  static inline std::int64_t blocker_ = -1;
};

TEST_F(ApiQueue, RunningRunShowsProgress) {
  Client c = client();
  const std::int64_t b = running_blocker();
  json v = wait_for(c, b, [](json x) {
    return is_terminal(x) ||
           (x["progress"]["fraction"].get<double>() > 0 && x["progress"]["updated_at"].is_string());
  });
  EXPECT_EQ(v["status"], "running");
  const double f = v["progress"]["fraction"];
  EXPECT_GT(f, 0);
  EXPECT_LT(f, 1);
  EXPECT_FALSE(v["progress"]["message"].get<std::string>().empty());
  EXPECT_EQ(v["attempt"], 1);
  EXPECT_TRUE(v["started_at"].is_string());
  EXPECT_TRUE(v["finished_at"].is_null());
  EXPECT_FALSE(v["links"].contains("result"));
  EXPECT_GE(v["work_blade_element_evaluations_max"].get<double>(), 2.0 * 2000 * 10000 * 10);
  // no result while it runs, and no artifacts yet
  const Reply result = c.get(run_path(b) + "/result");
  expect_problem(result, 409);
  EXPECT_NE(result.body.find("running"), std::string::npos) << result.body;
  const Reply artifacts = c.get(run_path(b) + "/artifacts");
  EXPECT_EQ(artifacts.status, 200);
  EXPECT_TRUE(artifacts.doc()["artifacts"].empty());
  EXPECT_EQ(c.get("/v1/runs?status=running").doc()["runs"].size(), 1u);
}

TEST_F(ApiQueue, LongPollOnAnUnchangedRunAnswers304AfterTheWait) {
  running_blocker();
  Client c = client();
  const auto [id, etag] = queued_run(c);
  ASSERT_GT(id, 0);
  const auto t0 = Clock::now();
  const Reply r = c.get(run_path(id) + "?wait=2", {{"If-None-Match", etag}});
  const double waited = seconds_since(t0);
  EXPECT_EQ(r.status, 304) << r.body.substr(0, 300);
  EXPECT_EQ(r.header("ETag"), etag);
  EXPECT_GE(waited, 1.5);
  EXPECT_LT(waited, 10.0);
  // without If-None-Match the wait ends with the document
  const Reply plain = c.get(run_path(id) + "?wait=1");
  EXPECT_EQ(plain.status, 200);
  EXPECT_EQ(plain.doc()["status"], "queued");
  const Reply result = c.get(run_path(id) + "/result");
  expect_problem(result, 409);
  expect_cancelled(cancel_queued(c, id), false);
}

TEST_F(ApiQueue, CancelOfAQueuedRunIs200Cancelled) {
  running_blocker();
  Client c = client();
  const std::int64_t id = queued_run(c).first;
  ASSERT_GT(id, 0);
  expect_cancelled(cancel_queued(c, id), false);
  expect_cancelled(c.get(run_path(id)).doc(), false);
  // cancel is idempotent: a cancelled run answers 200 again, unchanged
  json again = cancel_queued(c, id);
  expect_cancelled(again, false);
  EXPECT_EQ(again["finished_at"], c.get(run_path(id)).doc()["finished_at"]);
  // a cancelled run has no result
  expect_problem(c.get(run_path(id) + "/result"), 409);
  const auto cancelled = ids_of(c.get("/v1/runs?status=cancelled").doc()["runs"]);
  EXPECT_NE(std::find(cancelled.begin(), cancelled.end(), id), cancelled.end());
}

TEST_F(ApiQueue, CancelWithoutBodyOrContentLength) {
  running_blocker();
  Client c = client();
  const std::int64_t id = queued_run(c).first;
  ASSERT_GT(id, 0);
  const Reply r =
      raw_request(c.port(), "POST " + run_path(id) +
                                "/cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(r.status, 200) << r.body;
  expect_cancelled(r.doc(), false);
  expect_cancelled(c.get(run_path(id)).doc(), false);
}

TEST_F(ApiQueue, FullQueueAnswers429WithRetryAfter) {
  running_blocker();
  Client c = client();
  const httplib::Headers key = {{"Idempotency-Key", "queue-test-k1"}};
  const std::int64_t q1 = submit(c, tiny_spec(), key), q2 = queued_run(c).first;
  ASSERT_GT(q1, 0);
  ASSERT_GT(q2, 0);
  const auto expect_429 = [](const Reply &r) {
    expect_problem(r, 429);
    const std::string after = r.header("Retry-After");
    ASSERT_FALSE(after.empty());
    EXPECT_EQ(after.find_first_not_of("0123456789"), std::string::npos) << after;
    EXPECT_GT(std::stoi(after), 0);
  };
  expect_429(c.post("/v1/runs", tiny_spec()));
  expect_429(c.post("/v1/sweeps",
                    json{{"base", tiny_spec()},
                         {"parameters", {{{"path", "/simulation/blades"}, {"values", {4, 5}}}}}}));
  // a replay of a key names its run even now
  const Reply replay = c.post("/v1/runs", tiny_spec(), key);
  EXPECT_EQ(replay.status, 202);
  EXPECT_EQ(replay.header("Idempotent-Replayed"), "true");
  EXPECT_EQ(replay.doc().value("id", -1), q1);
  // nothing was added by the refused submissions
  EXPECT_EQ(c.get("/v1/runs?status=queued").doc()["runs"].size(), 2u);
  // room again after a cancel
  cancel_queued(c, q1);
  const std::int64_t q3 = queued_run(c).first;
  EXPECT_GT(q3, 0);
  expect_429(c.post("/v1/runs", tiny_spec()));
  cancel_queued(c, q2);
  cancel_queued(c, q3);
}

TEST_F(ApiQueue, TableOfAnUnfinishedSweepHasNullOutputs) {
  running_blocker();
  Client c = client();
  const Reply r = c.post(
      "/v1/sweeps", json{{"base", tiny_spec()},
                         {"parameters", {{{"path", "/simulation/blades"}, {"values", {4, 5}}}}}});
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string sweep = r.header("Location");
  json d = c.get(sweep).doc();
  EXPECT_EQ(d["counts"]["queued"], 2);
  EXPECT_EQ(d["done"], false);
  json rows = c.get(sweep + "/table?fields=vertical_force_mean_N").doc()["rows"];
  ASSERT_EQ(rows.size(), 2u);
  for (auto &row : rows) {
    EXPECT_EQ(row["status"], "queued");
    EXPECT_TRUE(row["vertical_force_mean_N"].is_null()) << row;
    cancel_queued(c, row["run_id"]);
  }
  json after = c.get(sweep).doc();
  EXPECT_EQ(after["counts"]["cancelled"], 2);
  EXPECT_EQ(after["counts"]["queued"], 0);
  EXPECT_EQ(after["done"], true);
}

// ends the blocker
TEST_F(ApiQueue, CancelOfTheRunningRunIs202ThenItEndsCancelled) {
  Client c = client();
  const std::int64_t b = running_blocker();
  const std::int64_t behind = queued_run(c).first;
  const Reply r = c.post(run_path(b) + "/cancel", std::string());
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_EQ(r.doc()["status"], "running");
  EXPECT_EQ(r.doc()["cancel_requested"], true);
  // asking again while it stops is fine
  const Reply again = c.post(run_path(b) + "/cancel", std::string());
  EXPECT_TRUE(again.status == 202 || again.doc().value("status", "") == "cancelled")
      << again.status;
  const auto t0 = Clock::now();
  json v = wait_terminal(c, b);
  EXPECT_LT(seconds_since(t0), 60.0);
  expect_cancelled(v, true);
  EXPECT_EQ(v["error"]["message"], "cancelled while running");
  const Reply after = c.post(run_path(b) + "/cancel", std::string());
  EXPECT_EQ(after.status, 200); // idempotent
  EXPECT_EQ(after.doc()["status"], "cancelled");
  expect_problem(c.get(run_path(b) + "/result"), 409);
  // the worker is free again: the run behind it succeeds
  EXPECT_EQ(wait_terminal(c, behind).value("status", ""), "succeeded");
}

// after the blocker: a run over its own time limit ends timed_out
TEST_F(ApiQueue, RunOverItsTimeLimitEndsTimedOut) {
  Client c = client();
  stop_blocker(c);
  const std::int64_t id = submit(c, json{{"spec", blocker_spec()}, {"time_limit_s", 1}});
  ASSERT_GT(id, 0);
  const auto t0 = Clock::now();
  json v = wait_terminal(c, id);
  EXPECT_LT(seconds_since(t0), 60.0);
  EXPECT_EQ(v["status"], "timed_out") << v.dump().substr(0, 400);
  ASSERT_TRUE(v["error"].is_object());
  EXPECT_EQ(v["error"]["code"], "time_limit");
  EXPECT_TRUE(v["finished_at"].is_string());
  expect_problem(c.get(run_path(id) + "/result"), 409);
  expect_problem(c.post(run_path(id) + "/cancel", std::string()), 409);
}

} // namespace
} // namespace wbtest::api

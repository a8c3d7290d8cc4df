// Crash and stop: kill -9 while runs are in flight (a restart on the same data folder finishes
// every run exactly once and the database passes integrity_check), no engine process outlives
// a killed server, SIGTERM/SIGINT drains and re-queues, a second signal exits at once, and
// clients do not hold the stop.
#include "resilience_support.hpp"

namespace {

using namespace wbtest;
using namespace wbtest::res;
using Clock = std::chrono::steady_clock;

// AddressSanitizer reserves terabytes of address space, so a sanitized engine cannot start
// under the server's default RLIMIT_AS for children (4 GB): sanitizer builds lift it. The
// sanitized engine is also several times slower, so runs there have fewer cycles.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kSlowdown = 4;
#else
constexpr int kSlowdown = 1;
#endif
std::vector<std::string> with_child_limits(std::vector<std::string> args) {
  if (kSlowdown > 1)
    args.insert(args.end(), {"--child-memory-mb", "100000000"});
  return args;
}
int cycles(int release_cycles, int at_least) {
  return std::max(at_least, release_cycles / kSlowdown);
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ~1 s in an engine child process (4e6 blade-element evaluations, above the default child
// threshold of 2e6; never below 2.4e6), ~0.3 s in a worker thread (1e6), or a few ms
std::string mixed_spec(int i) {
  switch (i % 5) {
  case 0:
    return run_spec(100, 4000, cycles(5, 3));
  case 2:
    return run_spec(50, 2000, cycles(5, 2));
  default:
    return small_spec();
  }
}
// a run that takes seconds (1.2e7 evaluations in Release: ~3 s in a child, ~4 s in a thread),
// long enough to be running through a 1 s drain
std::string long_spec(int release_cycles = 15) {
  return run_spec(100, 4000, cycles(release_cycles, 4));
}

std::vector<std::int64_t> submit_all(httplib::Client &c, const std::vector<std::string> &specs) {
  std::vector<std::int64_t> ids;
  for (const auto &s : specs)
    ids.push_back(submit_run(c, s));
  return ids;
}

// running now, with the engine started (progress reported)
bool is_running_with_progress(httplib::Client &c, std::int64_t id) {
  const auto r = c.Get(("/v1/runs/" + std::to_string(id)).c_str());
  if (!r || r->status != 200)
    return false;
  const json v = json::parse(r->body);
  return v.value("status", "") == "running" && v["progress"].value("fraction", 0.0) > 0;
}

// The database of a stopped server: every id once, each succeeded with a result and its
// artifacts once each, artifact files present with their recorded size, integrity ok.
void expect_all_succeeded_once(const fs::path &data, const std::vector<std::int64_t> &ids) {
  wb::store::Db db(db_path(data).string(), wb::store::OpenOptions{.read_only = true});
  EXPECT_EQ(wb::store::integrity_check(db), "ok");
  auto one = [&db](const std::string &sql) {
    auto s = db.prepare(sql);
    return s.step() ? s.i64(0) : -1;
  };
  const auto n = static_cast<std::int64_t>(ids.size());
  EXPECT_EQ(std::set<std::int64_t>(ids.begin(), ids.end()).size(), ids.size());
  EXPECT_EQ(one("SELECT COUNT(*) FROM runs"), n);
  EXPECT_EQ(one("SELECT COUNT(*) FROM runs WHERE state='succeeded' AND result_json IS NOT NULL"),
            n);
  for (const auto id : ids)
    EXPECT_EQ(one("SELECT COUNT(*) FROM runs WHERE id=" + std::to_string(id)), 1) << id;
  EXPECT_EQ(one("SELECT COUNT(*) FROM (SELECT run_id, name FROM artifacts GROUP BY run_id, name "
                "HAVING COUNT(*) > 1)"),
            0);
  EXPECT_EQ(one("SELECT COUNT(DISTINCT run_id) FROM artifacts"), n);
  EXPECT_EQ(one("SELECT COUNT(*) FROM artifacts WHERE run_id NOT IN (SELECT id FROM runs)"), 0);
  auto s = db.prepare("SELECT file, size FROM artifacts WHERE file IS NOT NULL");
  while (s.step()) {
    const fs::path f = data / "artifacts" / s.text(0);
    std::error_code ec;
    EXPECT_EQ(static_cast<std::int64_t>(fs::file_size(f, ec)), s.i64(1)) << f << " " << ec;
  }
}

// restarts a server on `data`, waits until every run is terminal, checks each succeeded,
// stops it with SIGTERM (exit 0) and checks the database
void restart_and_expect_all_succeed(const fs::path &data, const std::vector<std::int64_t> &ids,
                                    const std::vector<std::string> &extra = {"--workers", "2"}) {
  {
    ServerProcess srv(data, with_child_limits(extra));
    auto c = client_for(srv);
    const auto states = wait_all_terminal(*c, ids.size(), 240);
    EXPECT_EQ(states.size(), ids.size());
    for (const auto id : ids) {
      const auto it = states.find(id);
      EXPECT_TRUE(it != states.end() && it->second == "succeeded")
          << "run " << id << ": " << (it == states.end() ? "missing" : it->second);
    }
    EXPECT_EQ(srv.signal_and_wait(SIGTERM, 60), 0) << srv.log_text();
  }
  expect_all_succeeded_once(data, ids);
}

TEST(Crash, KillNineWithRunsInFlightLosesAndDuplicatesNothing) {
  TempDir dir("wb-crash");
  std::vector<std::string> specs;
  for (int i = 0; i < 30; ++i)
    specs.push_back(mixed_spec(i));
  std::vector<std::int64_t> ids;
  {
    ServerProcess srv(dir.path, with_child_limits({"--workers", "2"}));
    auto c = client_for(srv);
    ids = submit_all(*c, specs);
    // both workers busy and some runs already done
    ASSERT_TRUE(wait_until(
        [&] {
          const auto s = run_states(*c);
          return count_in(s, "running") >= 2 && count_in(s, "succeeded") >= 2;
        },
        120))
        << srv.log_text();
    srv.kill9();
  }
  const auto running = db_int(dir.path, "SELECT COUNT(*) FROM runs WHERE state='running'");
  const auto finished = db_int(dir.path, "SELECT COUNT(*) FROM runs WHERE state='succeeded'");
  EXPECT_GE(running, 1) << "the kill hit no run in flight";
  EXPECT_LT(finished, static_cast<std::int64_t>(ids.size())) << "everything was done already";
  restart_and_expect_all_succeed(dir.path, ids);
  // the runs that were in flight were reclaimed (retried once), no other run was
  EXPECT_EQ(db_int(dir.path, "SELECT COUNT(*) FROM runs WHERE retries > 0"), running);
  // a run that succeeded after its retry does not still report the crash as its error
  EXPECT_EQ(db_int(dir.path, "SELECT COUNT(*) FROM runs WHERE state='succeeded' AND "
                             "error_code IS NOT NULL"),
            0)
      << db_text(dir.path, "SELECT group_concat(id || ':' || error_code) FROM runs WHERE "
                           "error_code IS NOT NULL");
}

struct KilledChildRun {
  std::int64_t id = 0;
  std::vector<pid_t> engines; // children of the killed server
};

// A one-worker server runs a long run in an engine child process; once the engine reports
// progress the server is killed with SIGKILL.
KilledChildRun kill_during_child_run(const fs::path &data) {
  KilledChildRun k;
  ServerProcess srv(data, with_child_limits({"--workers", "1", "--child-threshold", "0"}));
  auto c = client_for(srv);
  k.id = submit_run(*c, run_spec(100, 4000, 60)); // ~15 s in the engine
  EXPECT_TRUE(wait_until(
      [&] {
        k.engines = children_of(srv.pid());
        return !k.engines.empty() && is_running_with_progress(*c, k.id);
      },
      60))
      << srv.log_text();
  srv.kill9();
  return k;
}

bool all_gone(const std::vector<pid_t> &pids) {
  for (const pid_t p : pids)
    if (process_alive(p))
      return false;
  return true;
}

// SIGKILL to what a killed server left behind
void reap_orphans(const std::vector<pid_t> &pids) {
  for (const pid_t p : pids)
    if (process_alive(p))
      ::kill(p, SIGKILL);
}

// The engine child of a killed server must not run on (its run is re-done by the next
// server; the orphan would burn a core, up to the run's time limit, beside it).
TEST(Crash, KillNineLeavesNoEngineProcessRunning) {
  TempDir dir("wb-crash");
  const KilledChildRun k = kill_during_child_run(dir.path);
  ASSERT_FALSE(k.engines.empty());
  const bool gone = wait_until([&] { return all_gone(k.engines); }, 5);
  reap_orphans(k.engines);
  EXPECT_TRUE(gone) << "the engine process of run " << k.id
                    << " kept running 5 s after its server was killed";
}

// The scratch folder of an attempt that died with its server is removed by the next server
// (else every crash leaves a spec, an engine log and partial outputs in <data>/tmp for good).
TEST(Crash, RestartRemovesTheScratchOfKilledAttempts) {
  TempDir dir("wb-crash");
  const KilledChildRun k = kill_during_child_run(dir.path);
  reap_orphans(k.engines);
  const fs::path scratch = dir.path / "tmp" / (std::to_string(k.id) + "-a1");
  ASSERT_TRUE(fs::exists(scratch)) << "the engine's scratch is not where this test looks";
  ServerProcess srv(dir.path, with_child_limits({"--workers", "1", "--child-threshold", "0"}));
  EXPECT_TRUE(wait_until([&] { return !fs::exists(scratch); }, 10))
      << scratch << " is still there after the restart";
  auto c = client_for(srv);
  c->Post(("/v1/runs/" + std::to_string(k.id) + "/cancel").c_str());
  EXPECT_EQ(srv.signal_and_wait(SIGTERM, 60), 0) << srv.log_text();
}

struct StopCase {
  const char *name;
  const char *child_threshold; // "0": the engine in a child process; huge: in a thread
  int signal;
};

void PrintTo(const StopCase &c, std::ostream *os) { *os << c.name; }

class GracefulStop : public ::testing::TestWithParam<StopCase> {};

// SIGTERM/SIGINT while a long run is running: exit 0 within the drain time and a little, the
// run back to queued (not counted as a retry), the stop recorded; a restart completes it.
TEST_P(GracefulStop, SignalRequeuesTheRunningRunAndExitsZero) {
  TempDir dir("wb-stop");
  const double drain = 1;
  std::int64_t id = 0;
  {
    ServerProcess srv(dir.path,
                      with_child_limits({"--workers", "1", "--drain", "1", "--child-threshold",
                                         GetParam().child_threshold}));
    auto c = client_for(srv);
    id = submit_run(*c, long_spec());
    ASSERT_TRUE(wait_until([&] { return is_running_with_progress(*c, id); }, 60));
    const auto t0 = Clock::now();
    const int code = srv.signal_and_wait(GetParam().signal, 60);
    const double took = seconds_since(t0);
    EXPECT_EQ(code, 0) << srv.log_text();
    EXPECT_LT(took, drain + 4) << "stop took " << took << " s with --drain 1";
  }
  const std::string sid = std::to_string(id);
  EXPECT_EQ(db_text(dir.path, "SELECT state FROM runs WHERE id=" + sid), "queued");
  EXPECT_EQ(db_int(dir.path, "SELECT retries FROM runs WHERE id=" + sid), 0);
  EXPECT_EQ(db_int(dir.path, "SELECT COUNT(*) FROM boots WHERE stopped_at IS NULL"), 0)
      << "the clean stop is not recorded";
  restart_and_expect_all_succeed(dir.path, {id}, {"--workers", "1"});
}

INSTANTIATE_TEST_SUITE_P(Executors, GracefulStop,
                         ::testing::Values(StopCase{"ChildSigterm", "0", SIGTERM},
                                           StopCase{"ThreadSigint", "1e12", SIGINT}),
                         [](const auto &p) { return std::string(p.param.name); });

// A second SIGTERM during the drain exits at once with 130; a restart completes every run.
TEST(SignalStop, SecondSigtermExitsAtOnceAndLosesNothing) {
  TempDir dir("wb-stop");
  std::vector<std::int64_t> ids;
  {
    ServerProcess srv(dir.path, {"--workers", "2", "--drain", "60", "--child-threshold", "1e12"});
    auto c = client_for(srv);
    ids = submit_all(*c, {long_spec(), long_spec(), small_spec(), small_spec(), small_spec()});
    ASSERT_TRUE(wait_until(
        [&] {
          return is_running_with_progress(*c, ids[0]) && is_running_with_progress(*c, ids[1]);
        },
        60));
    ASSERT_EQ(::kill(srv.pid(), SIGTERM), 0);
    EXPECT_EQ(srv.wait_exit(0.5), -1) << "exited before the drain was over";
    const auto t0 = Clock::now();
    const int code = srv.signal_and_wait(SIGTERM, 30);
    const double took = seconds_since(t0);
    EXPECT_EQ(code, 130) << srv.log_text();
    EXPECT_LT(took, 3) << "the second signal took " << took << " s";
  }
  {
    wb::store::Db db(db_path(dir.path).string(), wb::store::OpenOptions{.read_only = true});
    EXPECT_EQ(wb::store::integrity_check(db), "ok");
  }
  restart_and_expect_all_succeed(dir.path, ids);
}

// A long poll and an idle keep-alive connection open at SIGTERM do not hold the stop past
// the drain (plus cpp-httplib's 5 s keep-alive timeout at most).
TEST(SignalStop, OpenClientsDoNotHoldTheStop) {
  TempDir dir("wb-stop");
  std::vector<std::int64_t> ids;
  {
    ServerProcess srv(dir.path, {"--workers", "1", "--drain", "1", "--child-threshold", "1e12"});
    auto c = client_for(srv);
    ids = submit_all(*c, {long_spec(8), small_spec()});
    ASSERT_TRUE(wait_until([&] { return is_running_with_progress(*c, ids[0]); }, 60));
    // the second run stays queued behind the first: its long poll has nothing to report
    std::atomic<int> poll_status{0};
    std::thread poller([&] {
      auto pc = client_for(srv);
      const auto r = pc->Get(("/v1/runs/" + std::to_string(ids[1]) + "?wait=25").c_str());
      poll_status = r ? r->status : -1;
    });
    httplib::Client keep(srv.host(), srv.port());
    keep.set_keep_alive(true);
    ASSERT_EQ(status_of(keep.Get("/healthz")), 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto t0 = Clock::now();
    const int code = srv.signal_and_wait(SIGTERM, 60);
    const double took = seconds_since(t0);
    poller.join();
    EXPECT_EQ(code, 0) << srv.log_text();
    EXPECT_LT(took, 1 + 5 + 1.5) << "stop took " << took << " s";
    EXPECT_NE(poll_status.load(), 0);
  }
  restart_and_expect_all_succeed(dir.path, ids, {"--workers", "1"});
}

} // namespace

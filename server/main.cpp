// wingbeat-server: the REST service (docs/SERVER.md, docs/API.md).
//   wingbeat-server [--listen HOST:PORT] [--data DIR] [--workers N] [--token-file F] ...
// Every flag has an environment variable (WINGBEAT_LISTEN, WINGBEAT_DATA, ...); flags win.
// SIGINT/SIGTERM: stop accepting, let running jobs finish for --drain seconds, re-queue the
// rest, close the database. A second signal exits at once (the database is consistent at
// every commit, so nothing is lost: the next start reclaims the runs).
#include "api/api.hpp"
#include "http/server.hpp"
#include "queue/job_queue.hpp"
#include "queue/writer.hpp"
#include "store/db.hpp"
#include "workers/artifact_store.hpp"
#include "workers/pool.hpp"

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <pthread.h>
#include <random>
#include <sys/file.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct Options {
  std::string listen = "127.0.0.1:8080";
  std::string data = "./var";
  int workers = 0; // 0: hardware threads
  int http_threads = 32;
  int max_queued = 10000;
  int max_retries = 3;
  int max_sweep = 2000;
  double max_work = 2e8;
  double max_cfd_memory_mb = 2048;
  double time_limit_s = 600, max_time_limit_s = 3600;
  std::size_t max_body = 1 << 20;
  double lease_s = 30, heartbeat_s = 1, drain_s = 10;
  double child_threshold = 2e6;
  int commit_batch = 1024;
  double bench_commit_latency_ms = 0;
  std::size_t child_memory_mb = 4096;
  int plot_threads = 1; // 0: no plots
  std::string token_file, engine, web;
  bool quiet = false;
};

[[noreturn]] void usage(int code) {
  (code ? std::cerr : std::cout)
      << "usage: wingbeat-server [options]   (environment variable in brackets)\n"
         "  --listen HOST:PORT     address (WINGBEAT_LISTEN, default 127.0.0.1:8080; port 0 = "
         "any)\n"
         "  --data DIR             database and artifacts (WINGBEAT_DATA, default ./var)\n"
         "  --workers N            engine workers (WINGBEAT_WORKERS, default: CPU count)\n"
         "  --http-threads N       connection threads (WINGBEAT_HTTP_THREADS, default 32)\n"
         "  --token-file FILE      require 'Authorization: Bearer <first line of FILE>'\n"
         "                         (WINGBEAT_TOKEN_FILE; or WINGBEAT_TOKEN holds the token)\n"
         "  --max-queued N         waiting runs before 429 (WINGBEAT_MAX_QUEUED, 10000)\n"
         "  --max-sweep N          members per sweep (WINGBEAT_MAX_SWEEP, 2000)\n"
         "  --max-work N           blade-element evaluations per run (WINGBEAT_MAX_WORK, 2e8;\n"
         "                         a CFD run counts one per 20 cell steps)\n"
         "  --max-cfd-memory-mb N  memory of a CFD run's solver and fields\n"
         "                         (WINGBEAT_MAX_CFD_MEMORY_MB, 2048)\n"
         "  --max-body BYTES       request body limit (WINGBEAT_MAX_BODY, 1048576)\n"
         "  --time-limit S         default per-run time limit (WINGBEAT_TIME_LIMIT, 600)\n"
         "  --max-time-limit S     largest time limit a request may ask (WINGBEAT_MAX_TIME_LIMIT, "
         "3600)\n"
         "  --max-retries N        infrastructure retries (WINGBEAT_MAX_RETRIES, 3)\n"
         "  --lease S              lease length (WINGBEAT_LEASE, 30)\n"
         "  --heartbeat S          heartbeat and progress interval (WINGBEAT_HEARTBEAT, 1)\n"
         "  --drain S              grace for running jobs at stop (WINGBEAT_DRAIN, 10)\n"
         "  --child-threshold N    runs above N evaluations go to a child process\n"
         "                         (WINGBEAT_CHILD_THRESHOLD, 2e6; 0 = every run)\n"
         "  --child-memory-mb N    address-space limit of a child (WINGBEAT_CHILD_MEMORY_MB, "
         "4096)\n"
         "  --engine PATH          the wingbeat binary for child runs (WINGBEAT_ENGINE)\n"
         "  --plot-threads N       plot rendering threads, one OSMesa context each\n"
         "                         (WINGBEAT_PLOT_THREADS, 1; 0 = no plots)\n"
         "  --web DIR              static front end at / (WINGBEAT_WEB)\n"
         "  --max-commit-batch N   write operations per group commit (WINGBEAT_MAX_COMMIT_BATCH,\n"
         "                         1024; 1 = one commit per operation, for comparison)\n"
         "  --bench-commit-latency-ms MS  benchmarks only: sleep MS after every commit, to\n"
         "                         emulate a disk with a slow fsync (bench/load.sh)\n"
         "  --quiet                no start-up banner\n";
  std::exit(code);
}

double to_number(const std::string &flag, const std::string &v) {
  char *end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(d >= 0)) {
    std::cerr << "wingbeat-server: " << flag << " needs a non-negative number, got '" << v << "'\n";
    std::exit(64);
  }
  return d;
}

Options parse(int argc, char **argv) {
  Options o;
  struct Spec {
    const char *flag, *env;
    std::function<void(const std::string &)> set;
  };
  std::vector<Spec> specs = {
      {"--listen", "WINGBEAT_LISTEN", [&](auto v) { o.listen = v; }},
      {"--data", "WINGBEAT_DATA", [&](auto v) { o.data = v; }},
      {"--workers", "WINGBEAT_WORKERS",
       [&](auto v) { o.workers = int(to_number("--workers", v)); }},
      {"--http-threads", "WINGBEAT_HTTP_THREADS",
       [&](auto v) { o.http_threads = int(to_number("--http-threads", v)); }},
      {"--token-file", "WINGBEAT_TOKEN_FILE", [&](auto v) { o.token_file = v; }},
      {"--max-queued", "WINGBEAT_MAX_QUEUED",
       [&](auto v) { o.max_queued = int(to_number("--max-queued", v)); }},
      {"--max-sweep", "WINGBEAT_MAX_SWEEP",
       [&](auto v) { o.max_sweep = int(to_number("--max-sweep", v)); }},
      {"--max-work", "WINGBEAT_MAX_WORK", [&](auto v) { o.max_work = to_number("--max-work", v); }},
      {"--max-cfd-memory-mb", "WINGBEAT_MAX_CFD_MEMORY_MB",
       [&](auto v) { o.max_cfd_memory_mb = to_number("--max-cfd-memory-mb", v); }},
      {"--max-body", "WINGBEAT_MAX_BODY",
       [&](auto v) { o.max_body = std::size_t(to_number("--max-body", v)); }},
      {"--time-limit", "WINGBEAT_TIME_LIMIT",
       [&](auto v) { o.time_limit_s = to_number("--time-limit", v); }},
      {"--max-time-limit", "WINGBEAT_MAX_TIME_LIMIT",
       [&](auto v) { o.max_time_limit_s = to_number("--max-time-limit", v); }},
      {"--max-retries", "WINGBEAT_MAX_RETRIES",
       [&](auto v) { o.max_retries = int(to_number("--max-retries", v)); }},
      {"--lease", "WINGBEAT_LEASE", [&](auto v) { o.lease_s = to_number("--lease", v); }},
      {"--heartbeat", "WINGBEAT_HEARTBEAT",
       [&](auto v) { o.heartbeat_s = to_number("--heartbeat", v); }},
      {"--drain", "WINGBEAT_DRAIN", [&](auto v) { o.drain_s = to_number("--drain", v); }},
      {"--child-threshold", "WINGBEAT_CHILD_THRESHOLD",
       [&](auto v) { o.child_threshold = to_number("--child-threshold", v); }},
      {"--plot-threads", "WINGBEAT_PLOT_THREADS",
       [&](auto v) { o.plot_threads = int(to_number("--plot-threads", v)); }},
      {"--child-memory-mb", "WINGBEAT_CHILD_MEMORY_MB",
       [&](auto v) { o.child_memory_mb = std::size_t(to_number("--child-memory-mb", v)); }},
      {"--engine", "WINGBEAT_ENGINE", [&](auto v) { o.engine = v; }},
      {"--web", "WINGBEAT_WEB", [&](auto v) { o.web = v; }},
      {"--bench-commit-latency-ms", "WINGBEAT_BENCH_COMMIT_LATENCY_MS",
       [&](auto v) { o.bench_commit_latency_ms = to_number("--bench-commit-latency-ms", v); }},
      {"--max-commit-batch", "WINGBEAT_MAX_COMMIT_BATCH",
       [&](auto v) { o.commit_batch = std::max(1, int(to_number("--max-commit-batch", v))); }},
  };
  for (const auto &s : specs)
    if (const char *e = std::getenv(s.env))
      s.set(e);
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help")
      usage(0);
    if (a == "--quiet") {
      o.quiet = true;
      continue;
    }
    std::string value;
    const auto eq = a.find('=');
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    }
    bool found = false;
    for (const auto &s : specs)
      if (a == s.flag) {
        if (eq == std::string::npos) {
          if (i + 1 >= argc) {
            std::cerr << "wingbeat-server: " << a << " needs a value\n";
            usage(64);
          }
          value = argv[++i];
        }
        s.set(value);
        found = true;
      }
    if (!found) {
      std::cerr << "wingbeat-server: unknown option '" << a << "'\n";
      usage(64);
    }
  }
  if (!(o.lease_s >= 3 * o.heartbeat_s) || o.heartbeat_s <= 0) {
    std::cerr << "wingbeat-server: --lease (" << o.lease_s << " s) must be at least three "
              << "--heartbeat intervals (" << o.heartbeat_s << " s)\n";
    std::exit(64);
  }
  if (o.workers <= 0)
    o.workers = std::max(1u, std::thread::hardware_concurrency());
  if (o.http_threads < 4)
    o.http_threads = 4;
  o.plot_threads = std::clamp(o.plot_threads, 0, 64);
  return o;
}

std::string random_hex(int bytes) {
  std::random_device rd;
  std::string s;
  static const char *hex = "0123456789abcdef";
  for (int i = 0; i < bytes; ++i) {
    const unsigned v = rd() & 0xff;
    s += hex[v >> 4];
    s += hex[v & 15];
  }
  return s;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : p.parent_path();
}

std::string find_engine(const Options &o) {
  if (!o.engine.empty())
    return o.engine;
  for (const fs::path &p : {self_dir() / "../engine/wingbeat", self_dir() / "wingbeat"})
    if (fs::exists(p))
      return fs::weakly_canonical(p).string();
  return "wingbeat";
}

} // namespace

int main(int argc, char **argv) {
  wb::report::prepare_rendering(); // LP_NUM_THREADS, before any thread starts
  const Options o = parse(argc, argv);
  const auto colon = o.listen.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "wingbeat-server: --listen needs HOST:PORT, got '" << o.listen << "'\n";
    return 64;
  }
  wb::http::HttpConfig hc;
  hc.host = o.listen.substr(0, colon);
  hc.port = int(to_number("--listen port", o.listen.substr(colon + 1)));
  hc.threads = o.http_threads;
  hc.max_body_bytes = o.max_body;
  hc.web_dir = o.web;

  std::string token;
  if (!o.token_file.empty()) {
    std::ifstream in(o.token_file);
    if (!in || !std::getline(in, token) || token.empty()) {
      std::cerr << "wingbeat-server: cannot read a token from " << o.token_file << "\n";
      return 2;
    }
  } else if (const char *t = std::getenv("WINGBEAT_TOKEN")) {
    token = t;
  }
  if (!token.empty())
    hc.token_sha256 = wb::workers::sha256_hex(token); // only the hash is kept
  token.assign(token.size(), '\0');

  // signals are taken by a waiting thread (sigwait), never handled asynchronously
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try {
    fs::create_directories(o.data);
    fs::create_directories(fs::path(o.data) / "tmp");
    // one server per data folder
    const std::string lock_path = (fs::path(o.data) / "server.lock").string();
    const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
      std::cerr << "wingbeat-server: another server is using " << o.data << "\n";
      return 2;
    }
    // scratch folders of attempts that died with an earlier server (this one holds the lock)
    for (const auto &e : fs::directory_iterator(fs::path(o.data) / "tmp")) {
      std::error_code ec;
      fs::remove_all(e.path(), ec);
    }
    const std::string db_path = (fs::path(o.data) / "wingbeat.db").string();
    {
      wb::store::Db db(db_path);
      const std::string qc = wb::store::quick_check(db);
      if (qc != "ok") {
        std::cerr << "wingbeat-server: database quick_check failed: " << qc << "\n";
        return 2;
      }
      wb::store::migrate(db);
    }
    const std::string boot_id = random_hex(8);
    wb::queue::Writer writer(db_path, o.commit_batch, o.bench_commit_latency_ms);
    wb::queue::Limits limits;
    limits.max_queued = o.max_queued;
    limits.max_retries = o.max_retries;
    limits.lease_s = o.lease_s;
    wb::queue::JobQueue queue(writer, limits);
    writer.run([&](wb::store::Db &db) {
      db.prepare("INSERT INTO boots(id, pid, started_at) VALUES (?,?,?)")
          .bind(1, boot_id)
          .bind(2, static_cast<std::int64_t>(::getpid()))
          .bind(3, wb::store::now_ms())
          .run();
    });
    const int reclaimed = queue.reclaim_other_boots(boot_id);

    wb::store::ReaderPool readers(db_path, 4);
    wb::workers::ArtifactStore artifacts(fs::path(o.data) / "artifacts");
    wb::workers::PoolConfig pc;
    pc.workers = o.workers;
    pc.boot_id = boot_id;
    pc.heartbeat_s = o.heartbeat_s;
    pc.child_threshold_work = o.child_threshold;
    pc.child.engine = find_engine(o);
    pc.child.scratch = fs::path(o.data) / "tmp";
    pc.child.memory_limit_bytes = o.child_memory_mb << 20;
    // plots: a fixed number of rendering threads, each with one OSMesa context
    std::unique_ptr<wb::workers::PlotRenderer> plots;
    if (o.plot_threads > 0)
      plots = std::make_unique<wb::workers::PlotRenderer>(o.plot_threads);
    pc.plots = plots.get();
    wb::workers::WorkerPool pool(queue, artifacts, pc);

    wb::api::ApiConfig ac;
    ac.max_sweep_runs = o.max_sweep;
    ac.default_time_limit_s = std::min(o.time_limit_s, o.max_time_limit_s);
    ac.max_time_limit_s = o.max_time_limit_s;
    ac.max_work = o.max_work;
    ac.max_cfd_memory_bytes = o.max_cfd_memory_mb * 1048576.0;
    wb::api::HttpMetrics http_metrics;
    wb::api::Api api(ac, queue, readers, artifacts, &pool, http_metrics);
    api.set_writer_stats([&writer] { return writer.stats(); });
    api.set_plot_renderer(plots.get());
    wb::http::HttpServer http(hc, api, http_metrics);
    const int port = http.bind();
    pool.start();
    api.set_ready(true);
    if (!o.quiet)
      std::cout << "wingbeat-server " << ac.version << ": listening on http://" << hc.host << ":"
                << port << "/  (data " << fs::absolute(o.data).string() << ", " << o.workers
                << " workers" << (hc.token_sha256.empty() ? "" : ", bearer token required")
                << (reclaimed ? ", reclaimed " + std::to_string(reclaimed) + " runs" : "") << ")"
                << std::endl;
    else
      std::cout << "listening on " << hc.host << ":" << port << std::endl;

    std::thread listener([&] { http.serve(); });
    int sig = 0;
    sigwait(&sigs, &sig);
    std::cerr << "wingbeat-server: " << strsignal(sig) << ": stopping (again to exit at once)"
              << std::endl;
    // a second signal while draining exits immediately; the database is consistent at every
    // commit and the next start reclaims whatever was running
    std::thread second([sigs]() mutable {
      int s2 = 0;
      sigwait(&sigs, &s2);
      std::cerr << "wingbeat-server: second signal: exiting now" << std::endl;
      std::_Exit(130);
    });
    second.detach();
    api.set_ready(false);
    http.stop();
    listener.join();
    pool.stop(o.drain_s);
    writer.run([&](wb::store::Db &db) {
      db.prepare("UPDATE boots SET stopped_at=? WHERE id=?")
          .bind(1, wb::store::now_ms())
          .bind(2, boot_id)
          .run();
    });
    std::cerr << "wingbeat-server: stopped cleanly" << std::endl;
    return 0;
  } catch (const std::exception &e) {
    std::cerr << "wingbeat-server: " << e.what() << "\n";
    return 2;
  }
}

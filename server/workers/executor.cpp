#include "workers/executor.hpp"

#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <poll.h>
#include <sstream>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace wb::workers {

namespace {

std::string problems_text(const SimError &e) {
  std::string s;
  for (const auto &p : e.problems())
    s += (s.empty() ? "" : "; ") + (p.pointer.empty() ? std::string("(spec)") : p.pointer) + ": " +
         p.message;
  return s;
}

Outcome stopped() {
  Outcome o;
  o.kind = Outcome::kStopped;
  return o;
}

std::string read_file(const std::filesystem::path &p) {
  std::ifstream in(p, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// the binary files a result document lists ("artifacts": CFD field files), read from the
// engine's output folder; a name that is not a plain file name is refused
void add_listed_artifacts(const std::string &result_json, const std::filesystem::path &dir,
                          Outcome &out) {
  const Json doc = Json::parse(result_json);
  const auto it = doc.find("artifacts");
  if (it == doc.end() || !it->is_array())
    return;
  for (const Json &a : *it) {
    const std::string name = a.value("name", "");
    if (name.empty() || name[0] == '.' ||
        name.find_first_not_of(
            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") !=
            std::string::npos ||
        name == "result.json" || name == "timeseries.csv")
      throw std::runtime_error("the result lists an artifact with a bad name");
    out.artifacts.push_back({name, a.value("media_type", std::string("application/octet-stream")),
                             read_file(dir / name)});
  }
}

} // namespace

void split_result(const std::string &result_with_series, const std::string &csv, Outcome &out) {
  Json doc = Json::parse(result_with_series);
  out.summary_json = doc.value("summary", Json::object()).dump();
  Json lean = doc;
  lean.erase("time_series");
  out.result_json = lean.dump();
  out.artifacts.push_back({"result.json", "application/json", result_with_series});
  if (!csv.empty())
    out.artifacts.push_back({"timeseries.csv", "text/csv", csv});
}

Outcome run_in_thread(const queue::Claim &claim, RunContext &ctx) {
  Outcome out;
  try {
    const Json resolved = Json::parse(claim.resolved_json);
    // the service refuses file references at submission, so no base directory is needed
    const RunConfig cfg = build_config(resolved, ""); // empty: file references refused
    RunControl control;
    control.stop = &ctx.stop;
    control.progress = ctx.progress;
    const RunResult res = run_spec(cfg, control);
    if (res.status == RunStatus::kCancelled)
      return stopped();
    if (res.status == RunStatus::kFailed) {
      out.kind = Outcome::kFailed;
      out.error_code = "numerical";
      out.error_message = res.error;
      return out;
    }
    std::string csv;
    if (cfg.sim.csv && res.series.rows() > 0) {
      std::ostringstream ss;
      write_csv(res.series, ss);
      csv = ss.str();
    }
    split_result(result_document(cfg, res).dump(1) + "\n", csv, out);
    for (const RunArtifact &a : res.artifacts) // CFD field files
      out.artifacts.push_back({a.name, a.media_type, a.bytes});
    out.kind = Outcome::kSucceeded;
  } catch (const SimError &e) {
    out.kind = Outcome::kFailed;
    out.error_code = e.kind() == ErrorKind::kNumerical ? "numerical" : "invalid_spec";
    out.error_message = problems_text(e);
  } catch (const Json::parse_error &e) {
    out.kind = Outcome::kFailed;
    out.error_code = "invalid_spec";
    out.error_message = e.what();
  } catch (const std::bad_alloc &) {
    out.kind = Outcome::kFailed;
    out.error_code = "memory_limit";
    out.error_message = "the run ran out of memory";
  } catch (const std::exception &e) {
    out.kind = Outcome::kFailed;
    out.error_code = "engine_error";
    out.error_message = e.what();
  }
  return out;
}

Outcome run_in_child(const queue::Claim &claim, RunContext &ctx, const ChildOptions &opt) {
  Outcome out;
  namespace fs = std::filesystem;
  const fs::path dir =
      opt.scratch / (std::to_string(claim.id) + "-a" + std::to_string(claim.attempt));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir / "out", ec);
  if (ec) {
    out.kind = Outcome::kInfrastructure;
    out.error_code = "io";
    out.error_message = "cannot create " + dir.string() + ": " + ec.message();
    return out;
  }
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(d, e);
    }
  } cleanup{dir};
  {
    std::ofstream spec(dir / "spec.json");
    spec << claim.resolved_json;
    if (!spec) {
      out.kind = Outcome::kInfrastructure;
      out.error_code = "io";
      out.error_message = "cannot write the spec for the engine";
      return out;
    }
  }
  int pfd[2];
  if (::pipe2(pfd, O_CLOEXEC) != 0) {
    out.kind = Outcome::kInfrastructure;
    out.error_code = "io";
    out.error_message = std::string("pipe: ") + std::strerror(errno);
    return out;
  }
  // everything the child needs is prepared before fork: only async-signal-safe calls after
  const std::string engine = opt.engine.string(), spec_path = (dir / "spec.json").string(),
                    out_dir = (dir / "out").string(), log_path = (dir / "engine.log").string();
  // a CFD run may hold as much as the child's address space allows (capped where the command
  // line's range ends: an unlimited address space, as sanitizer builds use, is 2^29 MiB)
  const std::string memory_mb =
      std::to_string(std::min<std::size_t>(opt.memory_limit_bytes >> 20, std::size_t(1) << 29));
  const char *argv[] = {
      engine.c_str(),  "run", spec_path.c_str(), "--out",           out_dir.c_str(), "--quiet",
      "--progress-fd", "3",   "--max-memory-mb", memory_mb.c_str(), nullptr};
  const double cpu_limit = claim.time_limit_s + 5;
  [[maybe_unused]] rlimit as{static_cast<rlim_t>(opt.memory_limit_bytes),
                             static_cast<rlim_t>(opt.memory_limit_bytes)};
  rlimit cpu{static_cast<rlim_t>(cpu_limit), static_cast<rlim_t>(cpu_limit + 5)};
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t server_pid = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL); // the engine dies with the server
    if (::getppid() != server_pid)
      ::_exit(127);
#if !defined(__SANITIZE_ADDRESS__)
    // (a sanitizer build cannot reserve its shadow memory under any RLIMIT_AS)
    ::setrlimit(RLIMIT_AS, &as);
#endif
    ::setrlimit(RLIMIT_CPU, &cpu);
    // the server blocks SIGINT/SIGTERM (a sigwait thread takes them) and ignores SIGPIPE;
    // the engine must get its signals back, or SIGTERM could not stop it gently
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGPIPE, SIG_DFL);
    ::dup2(pfd[1], 3);
    if (log_fd >= 0) {
      ::dup2(log_fd, 1);
      ::dup2(log_fd, 2);
    }
    ::close_range(4, ~0U, 0); // no inherited sockets or database files
    ::execv(engine.c_str(), const_cast<char *const *>(argv));
    ::_exit(127);
  }
  ::close(pfd[1]);
  if (log_fd >= 0)
    ::close(log_fd);
  if (pid < 0) {
    ::close(pfd[0]);
    out.kind = Outcome::kInfrastructure;
    out.error_code = "spawn";
    out.error_message = std::string("fork: ") + std::strerror(errno);
    return out;
  }
  // progress lines "fraction<TAB>message\n" until the pipe closes; stop -> SIGTERM, SIGKILL
  std::string buf;
  bool term_sent = false, kill_sent = false;
  auto term_at = std::chrono::steady_clock::time_point::max();
  for (bool open = true; open;) {
    pollfd p{pfd[0], POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r > 0) {
      char chunk[4096];
      const ssize_t n = ::read(pfd[0], chunk, sizeof chunk);
      if (n <= 0) {
        open = false;
      } else {
        buf.append(chunk, static_cast<std::size_t>(n));
        std::size_t nl;
        while ((nl = buf.find('\n')) != std::string::npos) {
          const std::string line = buf.substr(0, nl);
          buf.erase(0, nl + 1);
          const auto tab = line.find('\t');
          if (ctx.progress && tab != std::string::npos) {
            char *end = nullptr;
            const double f = std::strtod(line.c_str(), &end);
            ctx.progress(f, line.substr(tab + 1));
          }
        }
      }
    }
    if (ctx.stop.load() && !term_sent) {
      ::kill(pid, SIGTERM);
      term_sent = true;
      term_at = std::chrono::steady_clock::now();
    }
    if (term_sent && !kill_sent &&
        std::chrono::steady_clock::now() - term_at >
            std::chrono::duration<double>(opt.kill_grace_s)) {
      ::kill(pid, SIGKILL);
      kill_sent = true;
    }
  }
  ::close(pfd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  auto log_tail = [&] {
    std::string log;
    try {
      log = read_file(log_path);
    } catch (...) {
    }
    if (log.size() > 2000)
      log = "..." + log.substr(log.size() - 2000);
    while (!log.empty() && (log.back() == '\n' || log.back() == ' '))
      log.pop_back();
    return log;
  };
  if (term_sent && ctx.stop_reason() != StopReason::kNone)
    return stopped();
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGXCPU) {
      ctx.request_stop(StopReason::kTimeout);
      return stopped();
    }
    out.kind = Outcome::kFailed;
    // a bad_alloc can abort the engine (thrown again while unwinding): still the memory limit
    if (log_tail().find("bad_alloc") != std::string::npos) {
      out.error_code = "memory_limit";
      out.error_message = "the run exceeded its memory limit of " +
                          std::to_string(opt.memory_limit_bytes >> 20) + " MiB";
      return out;
    }
    out.error_code = "engine_crashed";
    out.error_message = std::string("the engine process died of signal ") + std::to_string(sig) +
                        " (" + strsignal(sig) + ")";
    return out;
  }
  const int code = WEXITSTATUS(status);
  if (code == 0) {
    try {
      std::string csv;
      if (fs::exists(dir / "out" / "timeseries.csv"))
        csv = read_file(dir / "out" / "timeseries.csv");
      const std::string result = read_file(dir / "out" / "result.json");
      split_result(result, csv, out);
      add_listed_artifacts(result, dir / "out", out);
      out.kind = Outcome::kSucceeded;
    } catch (const std::exception &e) {
      out.kind = Outcome::kInfrastructure;
      out.error_code = "io";
      out.error_message = std::string("cannot read the engine's output: ") + e.what();
    }
    return out;
  }
  const std::string log = log_tail();
  out.kind = Outcome::kFailed;
  if (code == 127) {
    out.kind = Outcome::kInfrastructure;
    out.error_code = "spawn";
    out.error_message = "cannot start the engine " + engine;
  } else if (log.find("bad_alloc") != std::string::npos) {
    out.error_code = "memory_limit";
    out.error_message = "the run exceeded its memory limit of " +
                        std::to_string(opt.memory_limit_bytes >> 20) + " MiB";
  } else if (code == 2) {
    out.error_code = "invalid_spec";
    out.error_message = log;
  } else {
    out.error_code = "numerical";
    out.error_message = log;
  }
  return out;
}

} // namespace wb::workers

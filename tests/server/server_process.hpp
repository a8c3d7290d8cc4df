#pragma once
// Test helpers for the service: a temporary data folder, and the real wingbeat-server binary
// started on an ephemeral port of 127.0.0.1 (WB_SERVER_PATH), with its log kept in the data
// folder. Used by the HTTP, security and crash tests.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace wbtest {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string &tag = "wb") {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() /
           (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir &) = delete;
  TempDir &operator=(const TempDir &) = delete;
};

class ServerProcess {
public:
  // starts `wingbeat-server --listen 127.0.0.1:0 --data DIR --quiet` plus extra args and
  // waits for its "listening on HOST:PORT" line
  ServerProcess(const std::filesystem::path &data, std::vector<std::string> extra = {})
      : data_(data) {
    int out[2];
    if (::pipe(out) != 0)
      throw std::runtime_error("pipe");
    const std::string log = (data / "server.log").string();
    std::filesystem::create_directories(data);
    std::vector<std::string> args = {WB_SERVER_PATH, "--listen",    "127.0.0.1:0",
                                     "--data",       data.string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      FILE *f = std::fopen(log.c_str(), "a");
      if (f)
        ::dup2(fileno(f), 2);
      ::close(out[0]);
      std::vector<char *> argv;
      for (auto &a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
    char line[512];
    while (std::fgets(line, sizeof line, out_)) {
      const std::string s = line;
      const auto at = s.find("listening on ");
      if (at != std::string::npos) {
        const auto colon = s.rfind(':');
        port_ = std::stoi(s.substr(colon + 1));
        break;
      }
    }
    if (port_ <= 0) {
      int st = 0;
      ::waitpid(pid_, &st, 0);
      pid_ = -1;
      throw std::runtime_error("wingbeat-server did not start; log:\n" + log_text());
    }
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
    if (out_)
      std::fclose(out_);
  }
  ServerProcess(const ServerProcess &) = delete;
  ServerProcess &operator=(const ServerProcess &) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string host() const { return "127.0.0.1"; }

  // SIGKILL, no clean-up of any kind
  void kill9() {
    if (pid_ <= 0)
      return;
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  // send a signal and wait up to timeout for the exit; returns the exit status (or -1)
  int signal_and_wait(int sig, double timeout_s = 60) {
    if (pid_ <= 0)
      return -1;
    ::kill(pid_, sig);
    return wait_exit(timeout_s);
  }
  int wait_exit(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  std::string log_text() const {
    std::ifstream in(data_ / "server.log");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

private:
  std::filesystem::path data_;
  pid_t pid_ = -1;
  int port_ = 0;
  FILE *out_ = nullptr;
};

} // namespace wbtest

#pragma once
// Helpers of the security, crash and signal tests: raw HTTP over a plain TCP socket (so that
// nothing normalises a malformed or encoded request), httplib clients, run submission and
// polling, read-only looks into the database, and the processes a server left behind.
#include "server_process.hpp"
#include "store/db.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <netinet/in.h>
#include <poll.h>
#include <set>
#include <sys/socket.h>

namespace wbtest::res {

using nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------- raw HTTP

struct RawReply {
  std::string bytes;   // everything the server sent
  bool closed = false; // the server ended the connection (EOF or reset)

  // status code of the first response, 0 when there is none
  int status() const {
    if (bytes.rfind("HTTP/1.", 0) != 0 || bytes.size() < 12)
      return 0;
    return std::atoi(bytes.substr(9, 3).c_str());
  }
  // responses in the stream, walked by their Content-Length: more than one means the server
  // answered bytes of the request body as further requests
  int responses() const {
    int n = 0;
    for (std::size_t at = 0; at < bytes.size() && bytes.compare(at, 7, "HTTP/1.") == 0;) {
      ++n;
      const auto end = bytes.find("\r\n\r\n", at);
      if (end == std::string::npos)
        break;
      const RawReply one{bytes.substr(at, end + 4 - at), false};
      const std::string len = one.header("Content-Length");
      at = end + 4 + (len.empty() ? 0 : std::strtoull(len.c_str(), nullptr, 10));
    }
    return n;
  }
  std::string head() const { return bytes.substr(0, bytes.find("\r\n\r\n")); }
  // body of the first response (its Content-Length bytes when the header is there)
  std::string body() const {
    const auto at = bytes.find("\r\n\r\n");
    if (at == std::string::npos)
      return std::string();
    const std::string len = header("Content-Length");
    return len.empty() ? bytes.substr(at + 4)
                       : bytes.substr(at + 4, std::strtoull(len.c_str(), nullptr, 10));
  }
  // a response header of the first response ("" when absent), name case-insensitive
  std::string header(const std::string &name) const {
    std::string h = head(), want = "\r\n" + name + ":";
    auto lower = [](std::string s) {
      for (auto &c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return s;
    };
    const std::string lh = lower(h);
    const auto at = lh.find(lower(want));
    if (at == std::string::npos)
      return "";
    auto start = at + want.size();
    const auto end = h.find("\r\n", start);
    while (start < h.size() && h[start] == ' ')
      ++start;
    return h.substr(start, end == std::string::npos ? std::string::npos : end - start);
  }
};

// Sends `parts` on a fresh connection to 127.0.0.1:port, `pause_ms` apart (from a second
// thread, so a server that answers before reading everything does not block us; the sender
// gives up at the first error), and reads until the server closes, `quiet_s` pass without
// data, or `total_s` pass.
inline RawReply raw_exchange(int port, const std::vector<std::string> &parts, int pause_ms,
                             double quiet_s, double total_s) {
  RawReply out;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    ADD_FAILURE() << "socket: " << std::strerror(errno);
    return out;
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr *>(&addr), sizeof addr) != 0) {
    ADD_FAILURE() << "connect to port " << port << ": " << std::strerror(errno);
    ::close(fd);
    out.closed = true;
    return out;
  }
  timeval send_timeout{3, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &send_timeout, sizeof send_timeout);
  std::thread sender([fd, &parts, pause_ms] {
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (i > 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
      const std::string &p = parts[i];
      for (std::size_t sent = 0; sent < p.size();) {
        const std::size_t n = std::min<std::size_t>(p.size() - sent, 64 * 1024);
        const ssize_t r = ::send(fd, p.data() + sent, n, MSG_NOSIGNAL);
        if (r <= 0)
          return;
        sent += static_cast<std::size_t>(r);
      }
    }
  });
  const auto start = std::chrono::steady_clock::now();
  // the quiet period counts from the last part sent
  auto last_data = start + std::chrono::milliseconds(pause_ms * static_cast<int>(parts.size() - 1));
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now - start > std::chrono::duration<double>(total_s) ||
        now - std::max(last_data, start) > std::chrono::duration<double>(quiet_s))
      break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0)
      continue;
    char buf[16384];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      out.closed = true;
      break;
    }
    out.bytes.append(buf, static_cast<std::size_t>(n));
    last_data = std::max(last_data, std::chrono::steady_clock::now());
  }
  ::shutdown(fd, SHUT_RDWR); // unblocks the sender
  sender.join();
  ::close(fd);
  return out;
}

inline RawReply raw_http(int port, const std::string &request, double quiet_s = 1.5,
                         double total_s = 20) {
  return raw_exchange(port, {request}, 0, quiet_s, total_s);
}

// "GET <target> HTTP/1.1" with Connection: close and optional extra header lines
inline std::string raw_get(const std::string &target, const std::string &extra_headers = "") {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra_headers +
         "Connection: close\r\n\r\n";
}

// ---------------------------------------------------------------- httplib clients

inline std::unique_ptr<httplib::Client> client_for(const ServerProcess &s,
                                                   const std::string &token = "") {
  auto c = std::make_unique<httplib::Client>(s.host(), s.port());
  c->set_connection_timeout(5, 0);
  c->set_read_timeout(60, 0);
  c->set_write_timeout(30, 0);
  if (!token.empty())
    c->set_bearer_token_auth(token);
  return c;
}

inline httplib::Result post_json(httplib::Client &c, const std::string &path,
                                 const std::string &body) {
  return c.Post(path.c_str(), body, "application/json");
}

inline int status_of(const httplib::Result &r) { return r ? r->status : -1; }

inline bool healthy(const ServerProcess &s) {
  auto c = client_for(s);
  c->set_read_timeout(10, 0);
  const auto r = c->Get("/healthz");
  return r && r->status == 200;
}

// the problem document of a response, or null when the body is not application/problem+json
inline json problem_of(const httplib::Result &r) {
  if (!r || r->get_header_value("Content-Type").rfind("application/problem+json", 0) != 0)
    return nullptr;
  return json::parse(r->body, nullptr, false);
}

// ---------------------------------------------------------------- runs

// a quasi-steady run of the blowfly preset with the given resolution
inline std::string run_spec(int blades, int steps_per_cycle, int cycles) {
  return json{{"preset", "blowfly-lehmann"},
              {"simulation",
               {{"blades", blades}, {"steps_per_cycle", steps_per_cycle}, {"cycles", cycles}}}}
      .dump();
}
inline std::string small_spec() { return run_spec(5, 80, 1); }

// POST /v1/runs; the new run's id, or -1 (and a test failure) when it was not accepted
inline std::int64_t submit_run(httplib::Client &c, const std::string &spec) {
  const auto r = post_json(c, "/v1/runs", spec);
  if (!r || r->status != 202) {
    ADD_FAILURE() << "submit: status " << status_of(r) << " " << (r ? r->body : "");
    return -1;
  }
  return json::parse(r->body).at("id").get<std::int64_t>();
}

// id -> status of every run, walking GET /v1/runs page by page; empty map on an error
inline std::map<std::int64_t, std::string> run_states(httplib::Client &c) {
  std::map<std::int64_t, std::string> out;
  std::string path = "/v1/runs?limit=100";
  for (int page = 0; page < 1000; ++page) {
    const auto r = c.Get(path.c_str());
    if (!r || r->status != 200)
      return {};
    const json doc = json::parse(r->body, nullptr, false);
    if (doc.is_discarded() || !doc.contains("runs"))
      return {};
    for (const auto &run : doc["runs"])
      out[run.at("id").get<std::int64_t>()] = run.at("status").get<std::string>();
    if (!doc.contains("next_cursor") || doc["next_cursor"].is_null())
      break;
    path = "/v1/runs?limit=100&cursor=" + doc["next_cursor"].get<std::string>();
  }
  return out;
}

inline std::string run_status(httplib::Client &c, std::int64_t id) {
  const auto r = c.Get(("/v1/runs/" + std::to_string(id)).c_str());
  if (!r || r->status != 200)
    return "";
  return json::parse(r->body).value("status", "");
}

inline bool is_terminal(const std::string &s) {
  return s == "succeeded" || s == "failed" || s == "cancelled" || s == "timed_out";
}

inline int count_in(const std::map<std::int64_t, std::string> &states, const std::string &status) {
  int n = 0;
  for (const auto &[id, s] : states)
    n += s == status ? 1 : 0;
  return n;
}

// polls pred every poll_ms until it holds or timeout_s pass
inline bool wait_until(const std::function<bool()> &pred, double timeout_s, int poll_ms = 100) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (pred())
      return true;
    if (std::chrono::steady_clock::now() > end)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms));
  }
}

// waits until every run listed is terminal; returns the final states (empty on timeout)
inline std::map<std::int64_t, std::string>
wait_all_terminal(httplib::Client &c, std::size_t expected, double timeout_s) {
  std::map<std::int64_t, std::string> states;
  const bool done = wait_until(
      [&] {
        states = run_states(c);
        if (states.size() < expected)
          return false;
        for (const auto &[id, s] : states)
          if (!is_terminal(s))
            return false;
        return true;
      },
      timeout_s, 200);
  if (!done) {
    std::ostringstream ss;
    for (const auto &[id, s] : states)
      ss << " " << id << ":" << s;
    ADD_FAILURE() << "runs not all terminal after " << timeout_s << " s:" << ss.str();
    return {};
  }
  return states;
}

// ---------------------------------------------------------------- database

inline fs::path db_path(const fs::path &data) { return data / "wingbeat.db"; }

// first column of the first row of a query on a read-only connection
inline std::int64_t db_int(const fs::path &data, const std::string &sql) {
  wb::store::Db db(db_path(data).string(), wb::store::OpenOptions{.read_only = true});
  auto s = db.prepare(sql);
  return s.step() ? s.i64(0) : -1;
}
inline std::string db_text(const fs::path &data, const std::string &sql) {
  wb::store::Db db(db_path(data).string(), wb::store::OpenOptions{.read_only = true});
  auto s = db.prepare(sql);
  return s.step() ? s.text(0) : std::string();
}

// ---------------------------------------------------------------- processes

// the children of every thread of `pid` (a worker thread forks the engine)
inline std::vector<pid_t> children_of(pid_t pid) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto &task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream in(task.path() / "children");
    pid_t c = 0;
    while (in >> c)
      out.push_back(c);
  }
  return out;
}

// a process that exists and is not a zombie
inline bool process_alive(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat))
    return false;
  const auto paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
}

} // namespace wbtest::res

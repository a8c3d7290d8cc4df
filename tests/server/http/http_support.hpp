#pragma once
// Helpers of the HTTP API tests (tests/server/http): a client whose every answer is checked
// against the service's invariants (errors are application/problem+json with type, title,
// status and detail; nothing leaks internal columns or exception text; no 5xx), run
// submission and waiting through the long poll, URL encoding, SHA-256, a raw socket for the
// requests httplib cannot make, and one shared server for the suites that need no special
// flags.
#include "server_process.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <openssl/evp.h>

#include <arpa/inet.h>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <memory>
#include <netinet/in.h>
#include <set>
#include <sys/socket.h>
#include <thread>

namespace wbtest::api {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ------------------------------------------------------------------ answers

struct Reply {
  int status = -1; // -1: no answer at all
  std::string body;
  httplib::Headers headers; // names compare case-insensitively

  std::string header(const std::string &name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
  bool has_header(const std::string &name) const { return headers.count(name) != 0; }
  // media type without parameters
  std::string media_type() const {
    const std::string ct = header("Content-Type");
    return ct.substr(0, ct.find(';'));
  }
  // the body as JSON; a discarded value (is_discarded()) when it is not JSON
  json doc() const { return json::parse(body, nullptr, false); }
};

// Words that must never appear in an answer: internal columns of the runs table and the marks
// of exception text (nlohmann, libstdc++, SQLite).
inline const std::vector<std::string> &leak_markers() {
  static const std::vector<std::string> words = {
      "lease_owner", "lease_expires",   "resolved_json",  "heartbeat_at",    "claimed_at",
      "run_after",   "idempotency_key", "json.exception", "what():",         "std::",
      "sqlite",      "SQLITE",          "basic_string",   "terminate called"};
  return words;
}

// The invariants every answer of the service keeps; `what` names the request in failures.
inline void check_invariants(const std::string &what, const Reply &r) {
  SCOPED_TRACE(what);
  if (r.status < 0) {
    ADD_FAILURE() << "no answer";
    return;
  }
  EXPECT_LT(r.status, 500) << r.body.substr(0, 400);
  EXPECT_FALSE(r.has_header("EXCEPTION_WHAT")) << r.header("EXCEPTION_WHAT");
  for (const auto &w : leak_markers()) {
    EXPECT_EQ(r.body.find(w), std::string::npos)
        << "the body shows '" << w << "': " << r.body.substr(0, 400);
    for (const auto &[k, v] : r.headers)
      EXPECT_EQ(v.find(w), std::string::npos) << "header " << k << " shows '" << w << "'";
  }
  if (r.status >= 400) {
    EXPECT_EQ(r.media_type(), "application/problem+json") << r.body.substr(0, 400);
    const json p = r.doc();
    ASSERT_TRUE(p.is_object()) << "error body is not a JSON object: " << r.body.substr(0, 400);
    EXPECT_TRUE(p.contains("type") && p["type"].is_string()) << p.dump();
    EXPECT_TRUE(p.contains("title") && p["title"].is_string() &&
                !p["title"].get<std::string>().empty())
        << p.dump();
    EXPECT_EQ(p.value("status", -1), r.status) << p.dump();
    EXPECT_TRUE(p.contains("detail") && p["detail"].is_string() &&
                !p["detail"].get<std::string>().empty())
        << p.dump();
    if (p.contains("errors")) {
      ASSERT_TRUE(p["errors"].is_array()) << p.dump();
      for (const auto &e : p["errors"]) {
        ASSERT_TRUE(e.is_object()) << e.dump();
        ASSERT_TRUE(e.contains("path") && e["path"].is_string()) << e.dump();
        const std::string path = e["path"];
        EXPECT_TRUE(path.empty() || path[0] == '/') << "not a JSON pointer: " << path;
        EXPECT_TRUE(e.contains("message") && e["message"].is_string() &&
                    !e["message"].get<std::string>().empty())
            << e.dump();
      }
    }
  } else if (r.media_type() == "application/json") {
    EXPECT_FALSE(r.doc().is_discarded()) << "not JSON: " << r.body.substr(0, 400);
  }
}

// True when the problem document of `r` has an errors[] entry at exactly `path`.
inline bool has_error_at(const Reply &r, const std::string &path) {
  const json p = r.doc();
  if (!p.is_object() || !p.contains("errors") || !p["errors"].is_array())
    return false;
  for (const auto &e : p["errors"])
    if (e.is_object() && e.value("path", std::string("\x01")) == path)
      return true;
  return false;
}

// status and, when `path` is given, an errors[] entry at that JSON pointer
inline void expect_problem(const Reply &r, int status,
                           const std::optional<std::string> &path = {}) {
  EXPECT_EQ(r.status, status) << r.body.substr(0, 600);
  EXPECT_EQ(r.media_type(), "application/problem+json");
  if (path) {
    EXPECT_TRUE(has_error_at(r, *path))
        << "no error at '" << *path << "': " << r.body.substr(0, 600);
  }
}

// A request body the service must refuse with 422 and an error at `path`.
struct Refused {
  std::string what;
  json body;
  std::string path;
};

// ------------------------------------------------------------------ client

class Client {
public:
  explicit Client(int port) : port_(port), c_("127.0.0.1", port) {
    c_.set_connection_timeout(5, 0);
    c_.set_read_timeout(60, 0);
    c_.set_write_timeout(30, 0);
    c_.set_url_encode(false); // targets are encoded by the tests (url_encode)
  }
  int port() const { return port_; }

  Reply get(const std::string &target, const httplib::Headers &h = {}) {
    return answer("GET " + target, c_.Get(target.c_str(), h));
  }
  Reply post(const std::string &target, const std::string &body,
             const std::string &content_type = "application/json", const httplib::Headers &h = {}) {
    return answer("POST " + target, c_.Post(target.c_str(), h, body, content_type.c_str()));
  }
  Reply post(const std::string &target, const json &doc, const httplib::Headers &h = {}) {
    return post(target, doc.dump(), "application/json", h);
  }
  Reply send(const std::string &method, const std::string &target) {
    httplib::Request req;
    req.method = method;
    req.path = target;
    return answer(method + " " + target, c_.send(req));
  }

private:
  static Reply answer(const std::string &what, const httplib::Result &res) {
    Reply r;
    if (res) {
      r.status = res->status;
      r.body = res->body;
      r.headers = res->headers;
    }
    check_invariants(what, r);
    return r;
  }
  int port_;
  httplib::Client c_;
};

// bytes of a complete response: the head and then Content-Length bytes (or until the close)
inline bool response_complete(const std::string &bytes) {
  const auto head_end = bytes.find("\r\n\r\n");
  if (head_end == std::string::npos)
    return false;
  std::string head = bytes.substr(0, head_end);
  for (auto &ch : head)
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const auto at = head.find("\r\ncontent-length:");
  return at != std::string::npos &&
         bytes.size() >= head_end + 4 + std::strtoull(head.c_str() + at + 17, nullptr, 10);
}

// A request on a fresh socket, exactly as written (e.g. a POST with neither body nor
// Content-Length, which httplib's client never sends); read one response.
inline Reply raw_request(int port, const std::string &request) {
  Reply out;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    ADD_FAILURE() << "socket: " << std::strerror(errno);
    return out;
  }
  timeval tv{20, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string bytes;
  if (::connect(fd, reinterpret_cast<sockaddr *>(&addr), sizeof addr) == 0 &&
      ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size())) {
    char buf[8192];
    for (ssize_t n; !response_complete(bytes) && (n = ::recv(fd, buf, sizeof buf, 0)) > 0;)
      bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const auto head_end = bytes.find("\r\n\r\n");
  if (bytes.rfind("HTTP/1.", 0) == 0 && head_end != std::string::npos) {
    out.status = std::atoi(bytes.c_str() + 9);
    out.body = bytes.substr(head_end + 4);
    std::size_t at = bytes.find("\r\n") + 2;
    while (at < head_end) {
      const auto eol = bytes.find("\r\n", at);
      const std::string line = bytes.substr(at, eol - at);
      const auto colon = line.find(':');
      if (colon != std::string::npos)
        out.headers.emplace(line.substr(0, colon),
                            line.substr(line.find_first_not_of(' ', colon + 1)));
      at = eol + 2;
    }
  }
  check_invariants("raw " + request.substr(0, request.find('\r')), out);
  return out;
}

// POSTs every body to `target`; each must be a 422 naming its path
inline void expect_refused(Client &c, const std::string &target,
                           const std::vector<Refused> &cases) {
  for (const auto &k : cases) {
    SCOPED_TRACE(k.what.empty() ? k.body.dump().substr(0, 200) : k.what);
    expect_problem(c.post(target, k.body), 422, k.path);
  }
}

// ------------------------------------------------------------------ encoding, hashing

// percent-encodes everything but RFC 3986 unreserved characters (for query values)
inline std::string url_encode(const std::string &s) {
  static const char *hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

inline std::string sha256_hex(const std::string &bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &n, EVP_sha256(), nullptr) != 1)
    return "sha256 failed";
  static const char *hex = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < n; ++i) {
    out += hex[md[i] >> 4];
    out += hex[md[i] & 15];
  }
  return out;
}

// ------------------------------------------------------------------ runs

inline const std::set<std::string> &terminal_states() {
  static const std::set<std::string> s = {"succeeded", "failed", "cancelled", "timed_out"};
  return s;
}
inline bool is_terminal(const json &view) {
  return terminal_states().count(view.value("status", "")) != 0;
}

// a quasi-steady run small enough to take milliseconds (steps_per_cycle >= 80 for the
// blowfly's reversal time)
inline json tiny_spec(int blades = 5, const std::string &preset = "blowfly-lehmann") {
  return {{"preset", preset}, {"simulation", {{"blades", blades}, {"steps_per_cycle", 80}}}};
}
// the largest run the engine accepts (2e8 blade elements per wing, with the induced-velocity
// iteration on top: tens of seconds of work in a child process, more under the sanitizers), for
// a server started with a large --max-work: something to keep a worker busy, then cancel
inline json blocker_spec() {
  return {{"preset", "blowfly-lehmann"},
          {"simulation", {{"blades", 2000}, {"steps_per_cycle", 10000}, {"cycles", 10}}}};
}
inline constexpr const char *kBlockerMaxWork = "1e12";

inline std::string run_path(std::int64_t id) { return "/v1/runs/" + std::to_string(id); }

// POST /v1/runs expecting 202; the run id, or -1 after a test failure
inline std::int64_t submit(Client &c, const json &body, const httplib::Headers &h = {}) {
  const Reply r = c.post("/v1/runs", body, h);
  EXPECT_EQ(r.status, 202) << r.body.substr(0, 600);
  const json v = r.doc();
  if (r.status != 202 || !v.is_object() || !v.contains("id"))
    return -1;
  return v["id"].get<std::int64_t>();
}

// Polls a sweep until it is done; returns the last view (and fails the test at the timeout).
inline json wait_sweep_done(Client &c, std::int64_t id, double timeout_s = 120) {
  const auto t0 = Clock::now();
  json d;
  while (seconds_since(t0) < timeout_s) {
    d = c.get("/v1/sweeps/" + std::to_string(id)).doc();
    if (d.value("done", false))
      return d;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "sweep " << id << " not done after " << timeout_s
                << " s: " << d.dump().substr(0, 400);
  return d;
}

// Follows a run with long polls (?wait= and If-None-Match) until `done` holds for its view;
// returns the last view (and fails the test at the timeout).
inline json wait_for(Client &c, std::int64_t id, const std::function<bool(json)> &done,
                     double timeout_s = 120) {
  const auto t0 = Clock::now();
  std::string etag;
  json view;
  while (seconds_since(t0) < timeout_s) {
    // a first look without waiting, then long polls from the last ETag
    httplib::Headers h;
    if (!etag.empty())
      h.emplace("If-None-Match", etag);
    const Reply r = c.get(run_path(id) + (etag.empty() ? "" : "?wait=5"), h);
    if (r.status == 200) {
      view = r.doc();
      etag = r.header("ETag");
      if (done(view))
        return view;
    } else if (r.status != 304) {
      ADD_FAILURE() << "GET run " << id << ": " << r.status << " " << r.body.substr(0, 300);
      return view;
    }
  }
  ADD_FAILURE() << "run " << id << " did not reach the expected state in " << timeout_s
                << " s; last view " << view.dump().substr(0, 400);
  return view;
}
inline json wait_terminal(Client &c, std::int64_t id) {
  return wait_for(c, id, [](json v) { return is_terminal(v); });
}

// every page of GET `first` (a /v1/runs or /v1/sweeps query), following next_cursor;
// `member` is "runs" or "sweeps"
inline json all_pages(Client &c, const std::string &first, const std::string &member,
                      int max_pages = 1000) {
  json items = json::array();
  std::string target = first;
  const std::string sep = first.find('?') == std::string::npos ? "?" : "&";
  for (int page = 0; page < max_pages; ++page) {
    const Reply r = c.get(target);
    EXPECT_EQ(r.status, 200) << target << ": " << r.body.substr(0, 300);
    const json d = r.doc();
    if (r.status != 200 || !d.contains(member))
      break;
    for (const auto &x : d[member])
      items.push_back(x);
    if (!d.contains("next_cursor") || d["next_cursor"].is_null())
      return items;
    target = first + sep + "cursor=" + url_encode(d["next_cursor"].get<std::string>());
  }
  ADD_FAILURE() << first << ": pages did not end";
  return items;
}

inline std::vector<std::int64_t> ids_of(const json &items) {
  std::vector<std::int64_t> out;
  for (const auto &x : items)
    out.push_back(x.at("id").get<std::int64_t>());
  return out;
}

// ------------------------------------------------------------------ servers

// The server of the suites that need no special flags: two workers, at most 12 members per
// sweep. Started on first use, shared by every suite of the executable, killed at exit.
inline wbtest::ServerProcess &shared_server() {
  static wbtest::TempDir dir("wb-http-api");
  static wbtest::ServerProcess server(dir.path / "data", {"--workers", "2", "--max-sweep", "12"});
  return server;
}

// Base of the suites on the shared server: starts it before the suite's first test.
class SharedServerTest : public ::testing::Test {
public:
  static void SetUpTestSuite() { shared_server(); }

protected:
  Client client() { return Client(shared_server().port()); }
};

} // namespace wbtest::api

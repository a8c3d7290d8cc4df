#pragma once
// The HTTP front of the service: the only code that includes httplib.h. It maps routes to
// the handlers of api/, refuses what cpp-httplib 0.11.4 would mishandle (chunked or encoded
// request bodies bypass its payload limit, CVE-2025-46728), checks the bearer token, counts
// requests for /metrics, serves the static front end, and turns every ApiError or stray
// exception into application/problem+json, so no handler ever throws into the library.
#include "api/api.hpp"

#include <memory>
#include <string>

namespace wb::http {

struct HttpConfig {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (see bound_port())
  int threads = 32; // connection threads (keep-alive holds one per connection)
  std::size_t max_body_bytes = 1 << 20;
  int keep_alive_s = 5;
  int read_timeout_s = 10;
  int write_timeout_s = 30;
  std::string token_sha256; // hex sha256 of the bearer token; empty: no token required
  std::string web_dir;      // static files at / (empty: none)
};

class HttpServer {
public:
  HttpServer(HttpConfig cfg, api::Api &api, api::HttpMetrics &metrics);
  ~HttpServer();
  // binds (throws std::runtime_error when it cannot); then serve() blocks until stop()
  int bind();
  void serve();
  void stop();
  int bound_port() const { return port_; }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

// constant-time comparison of two equal-length strings
bool constant_time_equal(const std::string &a, const std::string &b);

} // namespace wb::http

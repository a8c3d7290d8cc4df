#include "http/server.hpp"

#include "workers/artifact_store.hpp"

#include <httplib.h>
#include <iostream>

namespace wb::http {

bool constant_time_equal(const std::string &a, const std::string &b) {
  if (a.size() != b.size())
    return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

struct HttpServer::Impl {
  HttpConfig cfg;
  api::Api &api;
  api::HttpMetrics &metrics;
  httplib::Server srv;
  Impl(HttpConfig c, api::Api &a, api::HttpMetrics &m) : cfg(std::move(c)), api(a), metrics(m) {}
};

namespace {

api::Request to_request(const httplib::Request &r) {
  api::Request out;
  out.method = r.method;
  out.path = r.path;
  out.body = r.body;
  for (const auto &[k, v] : r.params)
    out.query.emplace(k, v); // first value wins
  for (const auto &[k, v] : r.headers) {
    std::string lk = k;
    for (auto &c : lk)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.headers.emplace(lk, v);
  }
  for (std::size_t i = 1; i < r.matches.size(); ++i)
    out.params[i == 1 ? "id" : "name"] = r.matches[i];
  return out;
}

void write(httplib::Response &res, const api::Response &r) {
  res.status = r.status;
  for (const auto &[k, v] : r.headers)
    res.set_header(k, v);
  if (r.status != 304)
    res.set_content(r.body, r.content_type);
}

void write_problem(httplib::Response &res, const api::ApiError &e) {
  write(res, api::problem_response(e));
}

// A request refused before its body was read leaves the body on the connection, and
// cpp-httplib 0.11.4 would read it as the next request (it keeps the connection whatever the
// response says). A content provider that returns false once the body is out makes the
// library close the connection after this response.
void write_problem_and_close(httplib::Response &res, const api::ApiError &e) {
  const api::Response p = api::problem_response(e);
  res.status = p.status;
  for (const auto &[k, v] : p.headers)
    res.set_header(k, v);
  res.set_header("Connection", "close");
  auto body = std::make_shared<std::string>(p.body);
  res.set_content_provider(body->size(), p.content_type,
                           [body](size_t offset, size_t length, httplib::DataSink &sink) {
                             sink.write(body->data() + offset, length);
                             return false;
                           });
}

} // namespace

HttpServer::HttpServer(HttpConfig cfg, api::Api &api, api::HttpMetrics &metrics)
    : impl_(std::make_unique<Impl>(std::move(cfg), api, metrics)) {
  auto &srv = impl_->srv;
  Impl *im = impl_.get();
  const int threads = impl_->cfg.threads;
  srv.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  srv.set_payload_max_length(impl_->cfg.max_body_bytes);
  srv.set_keep_alive_timeout(impl_->cfg.keep_alive_s);
  srv.set_keep_alive_max_count(1000);
  srv.set_tcp_nodelay(true);
  // cpp-httplib's default socket options include SO_REUSEPORT, which would let a second
  // server bind the same port and split the connections between two databases
  srv.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  }); // headers and body are separate writes: no Nagle + delayed-ACK stall
  srv.set_read_timeout(impl_->cfg.read_timeout_s, 0);
  srv.set_write_timeout(impl_->cfg.write_timeout_s, 0);

  // before routing: refuse bodies the library cannot bound, check the token
  srv.set_pre_routing_handler([im](const httplib::Request &req, httplib::Response &res) {
    if (req.has_header("Transfer-Encoding")) {
      write_problem_and_close(res, {411,
                                    "Length Required",
                                    "chunked or otherwise transfer-encoded request bodies are not "
                                    "accepted; send Content-Length",
                                    {},
                                    {}});
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("Content-Encoding")) {
      write_problem_and_close(res, {415,
                                    "Unsupported Media Type",
                                    "compressed (Content-Encoding) request bodies are not accepted",
                                    {},
                                    {}});
      return httplib::Server::HandlerResponse::Handled;
    }
    const bool protected_path = req.path.rfind("/v1", 0) == 0 || req.path == "/metrics";
    if (protected_path && !im->cfg.token_sha256.empty()) {
      const std::string auth = req.get_header_value("Authorization");
      const std::string prefix = "Bearer ";
      const bool ok = auth.size() > prefix.size() && auth.compare(0, prefix.size(), prefix) == 0 &&
                      constant_time_equal(workers::sha256_hex(auth.substr(prefix.size())),
                                          im->cfg.token_sha256);
      if (!ok) {
        api::ApiError e{401,
                        "Unauthorized",
                        auth.empty() ? "this server requires a bearer token"
                                     : "the bearer token is not valid",
                        {},
                        {{"WWW-Authenticate", "Bearer realm=\"wingbeat\""}}};
        write_problem_and_close(res, e);
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    // cpp-httplib answers a bare 400 to a POST without Content-Length; a body-less cancel
    // (curl -X POST .../cancel) is common, so it is routed here, anything else gets 411
    if (req.method == "POST" && !req.has_header("Content-Length")) {
      const std::string pre = "/v1/runs/", post = "/cancel";
      const std::string &p = req.path;
      const bool is_cancel = p.size() > pre.size() + post.size() && p.rfind(pre, 0) == 0 &&
                             p.compare(p.size() - post.size(), post.size(), post) == 0 &&
                             p.find('/', pre.size()) == p.size() - post.size();
      if (is_cancel) {
        api::Request r;
        r.method = req.method;
        r.path = req.path;
        r.params["id"] = p.substr(pre.size(), p.size() - pre.size() - post.size());
        try {
          write(res, im->api.cancel_run(r));
        } catch (const api::ApiError &e) {
          write_problem(res, e);
        } catch (const std::exception &e) {
          write_problem(res, {500, "Internal Server Error", "the server could not answer", {}, {}});
        }
      } else {
        write_problem(res, {411,
                            "Length Required",
                            "a POST needs a Content-Length header (and a JSON body)",
                            {},
                            {}});
      }
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  using Handler = api::Response (api::Api::*)(const api::Request &);
  auto route = [im](Handler h) {
    return [im, h](const httplib::Request &req, httplib::Response &res) {
      try {
        write(res, (im->api.*h)(to_request(req)));
      } catch (const api::ApiError &e) {
        write_problem(res, e);
      } catch (const std::exception &e) {
        std::cerr << "wingbeat-server: " << req.method << " " << req.path << ": " << e.what()
                  << "\n";
        write_problem(res, {500,
                            "Internal Server Error",
                            "the server could not answer; the "
                            "error is in its log",
                            {},
                            {}});
      } catch (...) {
        write_problem(res, {500, "Internal Server Error", "the server could not answer", {}, {}});
      }
    };
  };
  const std::string id = R"(([^/]+))";
  srv.Get("/healthz", route(&api::Api::healthz));
  srv.Get("/readyz", route(&api::Api::readyz));
  srv.Get("/metrics", route(&api::Api::metrics));
  srv.Get("/v1", route(&api::Api::index));
  srv.Post("/v1/runs", route(&api::Api::submit_run));
  srv.Get("/v1/runs", route(&api::Api::list_runs));
  srv.Get("/v1/runs/" + id, route(&api::Api::get_run));
  srv.Post("/v1/runs/" + id + "/cancel", route(&api::Api::cancel_run));
  srv.Get("/v1/runs/" + id + "/result", route(&api::Api::get_result));
  srv.Get("/v1/runs/" + id + "/artifacts", route(&api::Api::list_artifacts));
  srv.Get("/v1/runs/" + id + "/artifacts/" + id, route(&api::Api::get_artifact));
  srv.Get("/v1/runs/" + id + "/plots", route(&api::Api::list_plots));
  srv.Get("/v1/runs/" + id + "/plots/([^/]+)\\.png", route(&api::Api::get_plot));
  srv.Post("/v1/validate", route(&api::Api::validate_run));
  srv.Post("/v1/sweeps", route(&api::Api::submit_sweep));
  srv.Get("/v1/sweeps", route(&api::Api::list_sweeps));
  srv.Get("/v1/sweeps/" + id, route(&api::Api::get_sweep));
  srv.Get("/v1/sweeps/" + id + "/table", route(&api::Api::sweep_table));
  srv.Get("/v1/sweeps/" + id + "/plot\\.png", route(&api::Api::sweep_plot));
  srv.Get("/v1/presets", route(&api::Api::list_presets));
  srv.Get("/v1/presets/" + id, route(&api::Api::get_preset));
  srv.Get("/v1/schemas", route(&api::Api::list_schemas));
  srv.Get("/v1/schemas/" + id, route(&api::Api::get_schema));

  if (!impl_->cfg.web_dir.empty())
    srv.set_mount_point("/", impl_->cfg.web_dir);

  // anything that reached no route, and every error status the library sets itself (413,
  // 400 for a malformed request line), answers as problem+json too
  srv.set_error_handler([](const httplib::Request &req, httplib::Response &res) {
    if (res.content_length_ == 0 &&
        (res.body.empty() || res.get_header_value("Content-Type") != "application/problem+json")) {
      const int st = res.status == 0 || res.status == -1 ? 500 : res.status;
      std::string detail = st == 404   ? "no resource at " + req.path.substr(0, 200)
                           : st == 413 ? "the request body is larger than this server accepts"
                                       : api::reason_phrase(st);
      write_problem(res, {st, api::reason_phrase(st), detail, {}, {}});
    }
  });
  srv.set_exception_handler(
      [](const httplib::Request &, httplib::Response &res, std::exception_ptr) {
        write_problem(res, {500, "Internal Server Error", "the server could not answer", {}, {}});
      });
  srv.set_logger([im](const httplib::Request &req, const httplib::Response &res) {
    // a fixed label set: a hostile method string must not reach /metrics
    static const char *known[] = {"GET", "POST", "HEAD", "PUT", "DELETE", "PATCH", "OPTIONS"};
    std::string method = "other";
    for (const char *k : known)
      if (req.method == k)
        method = k;
    im->metrics.count(method, res.status);
  });
}

HttpServer::~HttpServer() = default;

int HttpServer::bind() {
  auto &srv = impl_->srv;
  if (impl_->cfg.port == 0)
    port_ = srv.bind_to_any_port(impl_->cfg.host);
  else
    port_ = srv.bind_to_port(impl_->cfg.host, impl_->cfg.port) ? impl_->cfg.port : -1;
  if (port_ <= 0)
    throw std::runtime_error("cannot listen on " + impl_->cfg.host + ":" +
                             std::to_string(impl_->cfg.port));
  return port_;
}

void HttpServer::serve() { impl_->srv.listen_after_bind(); }
void HttpServer::stop() { impl_->srv.stop(); }

} // namespace wb::http

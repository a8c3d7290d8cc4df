#include "api/api.hpp"

#include <cctype>
#include <ctime>

namespace wb::api {

std::string reason_phrase(int s) {
  switch (s) {
  case 200:
    return "OK";
  case 202:
    return "Accepted";
  case 304:
    return "Not Modified";
  case 400:
    return "Bad Request";
  case 401:
    return "Unauthorized";
  case 403:
    return "Forbidden";
  case 404:
    return "Not Found";
  case 405:
    return "Method Not Allowed";
  case 409:
    return "Conflict";
  case 411:
    return "Length Required";
  case 413:
    return "Content Too Large";
  case 415:
    return "Unsupported Media Type";
  case 422:
    return "Unprocessable Content";
  case 429:
    return "Too Many Requests";
  case 503:
    return "Service Unavailable";
  default:
    return s >= 500 ? "Internal Server Error" : "Error";
  }
}

Response problem_response(const ApiError &e) {
  nlohmann::json doc = {{"type", "about:blank"},
                        {"title", e.title.empty() ? reason_phrase(e.status) : e.title},
                        {"status", e.status},
                        {"detail", e.detail}};
  if (!e.errors.empty()) {
    nlohmann::json errs = nlohmann::json::array();
    for (const auto &p : e.errors)
      errs.push_back({{"path", p.pointer}, {"message", p.message}});
    doc["errors"] = errs;
  }
  Response r;
  r.status = e.status;
  r.content_type = "application/problem+json";
  r.body = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  r.headers = e.headers;
  return r;
}

std::string url_encode(const std::string &s) {
  static const char *hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~')
      out += static_cast<char>(c);
    else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string iso8601_ms(std::int64_t ms) {
  const std::time_t t = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(ms % 1000));
  return buf;
}

Api::Api(ApiConfig cfg, queue::JobQueue &q, store::ReaderPool &readers,
         const workers::ArtifactStore &artifacts, const workers::WorkerPool *pool,
         const HttpMetrics &http_metrics)
    : cfg_(std::move(cfg)), q_(q), readers_(readers), artifacts_(artifacts), pool_(pool),
      http_metrics_(http_metrics) {}

std::int64_t Api::id_param(const Request &req, const char *what) {
  auto it = req.params.find("id");
  const std::string s = it == req.params.end() ? "" : it->second;
  std::int64_t v = 0;
  bool ok = !s.empty() && s.size() <= 18;
  for (char c : s) {
    if (!ok || c < '0' || c > '9') {
      ok = false;
      break;
    }
    v = v * 10 + (c - '0');
  }
  if (!ok || v <= 0)
    fail(404, "Not Found", std::string("no ") + what + " '" + s.substr(0, 40) + "'");
  return v;
}

std::string run_href(std::int64_t id) { return "/v1/runs/" + std::to_string(id); }

std::string run_state_or_404(store::Db &db, std::int64_t id) {
  auto s = db.prepare("SELECT state FROM runs WHERE id=?");
  s.bind(1, id);
  if (!s.step())
    fail(404, "Not Found", "no run " + std::to_string(id));
  return s.text(0);
}

Response json_response(int status, const nlohmann::json &doc) {
  Response r;
  r.status = status;
  r.body = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

int Api::page_limit(const Request &req) const {
  if (!req.has_query("limit"))
    return 50;
  long long l = -1;
  if (!whole_number(req.q("limit"), l) || l < 1 || l > cfg_.max_page)
    fail(400, "Bad Request", "limit must be from 1 to " + std::to_string(cfg_.max_page));
  return static_cast<int>(l);
}

} // namespace wb::api

#pragma once
// HTTP-free request and response values: server/http turns cpp-httplib's objects into these,
// so the handlers in api/ can be called (and tested) without a socket, and only server/http
// includes httplib.h.
#include "core/error.hpp"

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace wb::api {

struct Request {
  std::string method, path, body;
  std::map<std::string, std::string> params;  // path parameters ("id", "name")
  std::map<std::string, std::string> query;   // first value of each query parameter
  std::map<std::string, std::string> headers; // lower-case names
  std::string header(const std::string &lower_name) const {
    auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
  bool has_query(const std::string &k) const { return query.count(k) != 0; }
  std::string q(const std::string &k, const std::string &def = "") const {
    auto it = query.find(k);
    return it == query.end() ? def : it->second;
  }
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

// The one exception type of the API layer: the http wrapper turns it into
// application/problem+json (RFC 9457) with JSON-pointer paths in `errors`.
struct ApiError {
  int status = 500;
  std::string title, detail;
  std::vector<Problem> errors;
  std::vector<std::pair<std::string, std::string>> headers;
};

[[noreturn]] inline void fail(int status, std::string title, std::string detail,
                              std::vector<Problem> errors = {}) {
  throw ApiError{status, std::move(title), std::move(detail), std::move(errors), {}};
}

// a query value that is a whole number and nothing else ("5x" and "" are not)
inline bool whole_number(const std::string &s, long long &out) {
  if (s.empty() || s.size() > 18)
    return false;
  long long v = 0;
  std::size_t i = s[0] == '-' ? 1 : 0;
  if (i == s.size())
    return false;
  for (; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9')
      return false;
    v = v * 10 + (s[i] - '0');
  }
  out = s[0] == '-' ? -v : v;
  return true;
}
std::string url_encode(const std::string &s);

Response problem_response(const ApiError &e);
std::string reason_phrase(int status);

} // namespace wb::api

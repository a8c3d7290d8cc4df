#pragma once
// Request bodies are checked before and after parsing, so no document can exhaust the stack
// (nesting), the schema validator (valijson's std::regex on long strings) or memory.
#include "api/types.hpp"
#include "study/spec.hpp"

#include <nlohmann/json.hpp>

namespace wb::api {

struct JsonLimits {
  int max_depth = 64;                   // arrays and objects nested
  std::size_t max_string_chars = 10000; // any string value or key
};

// Parses a request body: 415 unless the content type is JSON, 400 for malformed or too deep
// JSON, 422 with the pointer of an over-long string.
nlohmann::json parse_body(const Request &req, const JsonLimits &limits);
// pointer -> message for every over-long string (keys included)
void check_strings(const nlohmann::json &doc, const JsonLimits &limits, const std::string &base,
                   std::vector<Problem> &out);
// RFC 6901 escaping of one reference token
inline std::string pointer_token(const std::string &key) { return json_pointer_token(key); }

} // namespace wb::api

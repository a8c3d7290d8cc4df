#include "api/json_guard.hpp"

namespace wb::api {

namespace {
// depth of nesting outside strings; stops early once over the limit
int nesting_depth(const std::string &s, int limit) {
  int depth = 0, max_depth = 0;
  bool in_string = false, escape = false;
  for (char c : s) {
    if (in_string) {
      if (escape)
        escape = false;
      else if (c == '\\')
        escape = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '{' || c == '[') {
      max_depth = std::max(max_depth, ++depth);
      if (max_depth > limit)
        return max_depth;
    } else if (c == '}' || c == ']')
      --depth;
  }
  return max_depth;
}
} // namespace

void check_strings(const nlohmann::json &doc, const JsonLimits &limits, const std::string &base,
                   std::vector<Problem> &out) {
  if (out.size() >= 20)
    return;
  if (doc.is_string()) {
    const auto n = doc.get_ref<const std::string &>().size();
    if (n > limits.max_string_chars)
      out.push_back({base, "string of " + std::to_string(n) + " characters; the limit is " +
                               std::to_string(limits.max_string_chars)});
  } else if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string p = base + "/" + pointer_token(it.key());
      if (it.key().size() > limits.max_string_chars)
        out.push_back({base, "member name of " + std::to_string(it.key().size()) +
                                 " characters; the limit is " +
                                 std::to_string(limits.max_string_chars)});
      else
        check_strings(*it, limits, p, out);
    }
  } else if (doc.is_array()) {
    for (std::size_t i = 0; i < doc.size(); ++i)
      check_strings(doc[i], limits, base + "/" + std::to_string(i), out);
  }
}

nlohmann::json parse_body(const Request &req, const JsonLimits &limits) {
  std::string ct = req.header("content-type");
  const auto semi = ct.find(';');
  if (semi != std::string::npos)
    ct = ct.substr(0, semi);
  while (!ct.empty() && ct.back() == ' ')
    ct.pop_back();
  for (auto &c : ct)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ct != "application/json")
    fail(415, "Unsupported Media Type",
         "the request body must be JSON with Content-Type: application/json (got '" +
             req.header("content-type") + "')");
  if (req.body.empty())
    fail(400, "Bad Request", "the request body is empty; a JSON document is expected");
  const int depth = nesting_depth(req.body, limits.max_depth);
  if (depth > limits.max_depth)
    fail(400, "Bad Request",
         "JSON nested more than " + std::to_string(limits.max_depth) + " levels deep");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(req.body);
  } catch (const nlohmann::json::parse_error &e) {
    fail(400, "Bad Request",
         "malformed JSON at byte " + std::to_string(e.byte) + ": " +
             std::string(e.what()).substr(std::string(e.what()).find(':') + 1));
  } catch (const nlohmann::json::out_of_range &) {
    fail(400, "Bad Request", "malformed JSON: a number is out of range");
  } catch (const nlohmann::json::exception &) {
    fail(400, "Bad Request", "malformed JSON");
  }
  std::vector<Problem> problems;
  check_strings(doc, limits, "", problems);
  if (!problems.empty())
    fail(422, "Unprocessable Content", "a string in the document is too long", problems);
  return doc;
}

} // namespace wb::api

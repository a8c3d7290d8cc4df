// /v1/presets and /v1/schemas: the documents compiled into the engine.
#include "api/api.hpp"
#include "study/embedded.hpp"
#include "study/spec.hpp"

#include <sstream>

namespace wb::api {

using nlohmann::json;

namespace {
std::vector<std::string> schema_names() {
  std::vector<std::string> out;
  std::istringstream in(embedded_schema(""));
  std::string line;
  while (std::getline(in, line))
    if (!line.empty())
      out.push_back(line);
  return out;
}
// the route's one capture (server/http names it "id")
std::string name_param(const Request &req) {
  auto it = req.params.find("name");
  if (it == req.params.end())
    it = req.params.find("id");
  return it == req.params.end() ? "" : it->second;
}
} // namespace

Response Api::list_presets(const Request &) {
  json out = {{"presets", json::array()}};
  for (const auto &[id, doc] : presets())
    out["presets"].push_back({{"id", id},
                              {"name", doc.value("name", "")},
                              {"description", doc.value("description", "")},
                              {"extends", doc.value("preset", json(nullptr))},
                              {"sources", doc.value("sources", json::array())},
                              {"href", "/v1/presets/" + id}});
  Response r;
  r.body = out.dump();
  r.headers.push_back({"Cache-Control", "max-age=60"});
  return r;
}

Response Api::get_preset(const Request &req) {
  const std::string name = name_param(req);
  const auto &ps = presets();
  const auto p = ps.find(name);
  if (p == ps.end())
    fail(404, "Not Found", "no preset '" + name.substr(0, 80) + "'; GET /v1/presets lists them");
  json out = p->second;
  // the resolved document (preset chain merged) is what a run with {"preset": id} starts from
  try {
    out = {{"id", name}, {"document", p->second}, {"resolved", resolve_spec({{"preset", name}})}};
  } catch (const SimError &) {
    out = {{"id", name}, {"document", p->second}};
  }
  Response r;
  r.body = out.dump();
  return r;
}

Response Api::list_schemas(const Request &) {
  json out = {{"schemas", json::array()}};
  for (const auto &n : schema_names())
    out["schemas"].push_back({{"name", n}, {"href", "/v1/schemas/" + n}});
  Response r;
  r.body = out.dump();
  return r;
}

Response Api::get_schema(const Request &req) {
  const std::string name = name_param(req);
  for (const auto &n : schema_names())
    if (n == name) {
      Response r;
      r.content_type = "application/schema+json";
      r.body = embedded_schema(n);
      r.headers.push_back({"Cache-Control", "max-age=60"});
      return r;
    }
  fail(404, "Not Found", "no schema '" + name.substr(0, 80) + "'; GET /v1/schemas lists them");
}

} // namespace wb::api

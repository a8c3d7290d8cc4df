// HTTP tests of the read-only resources: /v1 (index), /v1/presets, /v1/schemas, /healthz,
// /readyz and /metrics (Prometheus text), and of the listening socket itself.
#include "http_support.hpp"

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

#include <map>
#include <regex>
#include <sstream>
#include <thread>

namespace wbtest::api {
namespace {

class ApiCatalog : public SharedServerTest {};

TEST_F(ApiCatalog, IndexLinksToEveryResource) {
  Client c = client();
  const Reply r = c.get("/v1");
  ASSERT_EQ(r.status, 200);
  json d = r.doc();
  EXPECT_EQ(d["service"], "wingbeat");
  EXPECT_TRUE(d["version"].is_string());
  for (const char *k : {"runs", "sweeps", "presets", "schemas", "health", "ready", "metrics"}) {
    SCOPED_TRACE(k);
    ASSERT_TRUE(d["links"].contains(k));
    EXPECT_EQ(c.get(d["links"][k].get<std::string>()).status, 200);
  }
}

TEST_F(ApiCatalog, PresetsListIdsAndSources) {
  Client c = client();
  const Reply r = c.get("/v1/presets");
  ASSERT_EQ(r.status, 200);
  json list = r.doc()["presets"];
  ASSERT_TRUE(list.is_array());
  std::map<std::string, json> by_id;
  for (const auto &p : list)
    by_id[p.at("id").get<std::string>()] = p;
  for (const char *id :
       {"blowfly-lehmann", "musca-engels", "drosophila-engels", "hawkmoth-forward"})
    EXPECT_TRUE(by_id.count(id)) << id;
  json &blowfly = by_id["blowfly-lehmann"];
  EXPECT_FALSE(blowfly.value("name", "").empty());
  EXPECT_FALSE(blowfly.value("description", "").empty());
  EXPECT_EQ(blowfly["href"], "/v1/presets/blowfly-lehmann");
  ASSERT_TRUE(blowfly["sources"].is_object()) << blowfly["sources"];
  EXPECT_TRUE(blowfly["sources"].contains("/kinematics/frequency_hz"));
  EXPECT_TRUE(blowfly["extends"].is_null());
  // a preset built on another names a listed one
  int derived = 0;
  for (auto &[id, p] : by_id) {
    if (!p["extends"].is_null()) {
      ++derived;
      EXPECT_TRUE(by_id.count(p["extends"].get<std::string>())) << id << " " << p["extends"];
    }
  }
  EXPECT_GT(derived, 0);
  // every href answers
  for (auto &[id, p] : by_id) {
    SCOPED_TRACE(id);
    const Reply one = c.get(p.at("href").get<std::string>());
    ASSERT_EQ(one.status, 200);
    EXPECT_EQ(one.doc()["id"], id);
    EXPECT_TRUE(one.doc()["document"].is_object());
  }
}

TEST_F(ApiCatalog, PresetDocumentAndResolvedSpec) {
  Client c = client();
  const Reply r = c.get("/v1/presets/blowfly-lehmann");
  ASSERT_EQ(r.status, 200) << r.body;
  json d = r.doc();
  EXPECT_EQ(d["id"], "blowfly-lehmann");
  EXPECT_EQ(d["document"]["kinematics"]["frequency_hz"], 150);
  EXPECT_EQ(d["resolved"]["kinematics"]["frequency_hz"], 150);
  EXPECT_EQ(d["resolved"]["insect"]["body"]["mass_kg"], d["document"]["insect"]["body"]["mass_kg"]);
  // a derived preset resolves its chain
  const Reply dr = c.get("/v1/presets/hawkmoth-forward-2.1");
  ASSERT_EQ(dr.status, 200) << dr.body;
  json derived = dr.doc();
  ASSERT_TRUE(derived["document"]["preset"].is_string());
  EXPECT_TRUE(derived["resolved"]["insect"].is_object());
  EXPECT_TRUE(derived["resolved"]["kinematics"].is_object()); // the chain is merged
  for (const char *bad : {"/v1/presets/nope", "/v1/presets/..", "/v1/presets/BLOWFLY-LEHMANN"}) {
    SCOPED_TRACE(bad);
    expect_problem(c.get(bad), 404);
  }
}

TEST_F(ApiCatalog, SchemasAreJsonSchemas) {
  Client c = client();
  const Reply r = c.get("/v1/schemas");
  ASSERT_EQ(r.status, 200);
  json list = r.doc()["schemas"];
  ASSERT_TRUE(list.is_array());
  ASSERT_FALSE(list.empty());
  bool run_spec = false;
  for (auto &s : list) {
    const std::string name = s.at("name");
    SCOPED_TRACE(name);
    run_spec = run_spec || name == "run_spec";
    EXPECT_EQ(s["href"], "/v1/schemas/" + name);
    const Reply one = c.get(s["href"].get<std::string>());
    ASSERT_EQ(one.status, 200);
    EXPECT_EQ(one.media_type(), "application/schema+json");
    json schema = one.doc();
    ASSERT_TRUE(schema.is_object()) << one.body.substr(0, 200);
    EXPECT_NE(schema.value("$schema", "").find("json-schema.org"), std::string::npos);
  }
  EXPECT_TRUE(run_spec) << list.dump();
  const Reply rs = c.get("/v1/schemas/run_spec");
  ASSERT_EQ(rs.status, 200) << rs.body;
  json schema = rs.doc();
  EXPECT_EQ(schema["type"], "object");
  ASSERT_TRUE(schema["properties"].is_object());
  for (const char *k : {"preset", "simulation", "kinematics", "insect", "aero"})
    EXPECT_TRUE(schema["properties"].contains(k)) << k;
  expect_problem(c.get("/v1/schemas/nope"), 404);
}

// the named schema compiled by valijson (draft 7), as the engine does; null when it cannot be
std::shared_ptr<valijson::Schema> compiled(Client &c, const std::string &name) {
  const Reply r = c.get("/v1/schemas/" + name);
  EXPECT_EQ(r.status, 200) << name << ": " << r.body.substr(0, 200);
  json doc = r.doc();
  if (r.status != 200 || !doc.is_object())
    return nullptr;
  auto schema = std::make_shared<valijson::Schema>();
  try {
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    valijson::adapters::NlohmannJsonAdapter adapter(doc);
    parser.populateSchema(adapter, *schema);
  } catch (const std::exception &e) {
    ADD_FAILURE() << "schema " << name << " does not compile: " << e.what();
    return nullptr;
  }
  return schema;
}

bool conforms(const valijson::Schema &schema, const json &doc) {
  valijson::Validator validator;
  valijson::adapters::NlohmannJsonAdapter adapter(doc);
  return validator.validate(schema, adapter, nullptr);
}

// The published schemas describe what the server produces: a run's result document follows
// "result", its resolved spec follows "run_spec", and a spec the server refuses does not.
TEST_F(ApiCatalog, SchemasDescribeTheServersDocuments) {
  Client c = client();
  const auto run_spec = compiled(c, "run_spec");
  const auto result = compiled(c, "result");
  ASSERT_TRUE(run_spec && result);
  const std::int64_t id = submit(c, tiny_spec());
  ASSERT_EQ(wait_terminal(c, id).value("status", ""), "succeeded");
  json doc = c.get(run_path(id) + "/artifacts/result.json").doc();
  EXPECT_TRUE(conforms(*result, doc));
  ASSERT_TRUE(doc.contains("spec"));
  EXPECT_TRUE(conforms(*run_spec, doc["spec"]));
  json bad = doc["spec"];
  bad["simulation"]["blades"] = -5;
  EXPECT_FALSE(conforms(*run_spec, bad));
}

TEST_F(ApiCatalog, HealthAndReadiness) {
  Client c = client();
  const Reply h = c.get("/healthz");
  ASSERT_EQ(h.status, 200);
  EXPECT_EQ(h.doc()["status"], "ok");
  EXPECT_EQ(h.doc()["version"], c.get("/v1").doc()["version"]);
  const Reply ready = c.get("/readyz");
  ASSERT_EQ(ready.status, 200) << ready.body;
  EXPECT_EQ(ready.doc()["status"], "ready");
  EXPECT_EQ(ready.doc()["workers"], 2); // --workers 2
}

std::vector<std::string> split_lines(const std::string &text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    out.push_back(line);
  return out;
}

// name{labels} -> value of every sample line; fails on a line that is not Prometheus text
std::map<std::string, double> samples(const std::string &text, std::set<std::string> &typed) {
  static const std::regex sample(
      R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{[a-zA-Z_][a-zA-Z0-9_]*="[^"]*"(,[a-zA-Z_][a-zA-Z0-9_]*="[^"]*")*\})? (\S+)$)");
  static const std::regex type_line(
      R"(^# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram|summary|untyped)$)");
  std::map<std::string, double> out;
  for (const auto &line : split_lines(text)) {
    std::smatch m;
    if (line.rfind("# HELP ", 0) == 0)
      continue;
    if (std::regex_match(line, m, type_line)) {
      typed.insert(m[1]);
      continue;
    }
    if (!std::regex_match(line, m, sample)) {
      ADD_FAILURE() << "not a Prometheus sample: '" << line << "'";
      continue;
    }
    const std::string v = m[4];
    out[m[1].str() + m[2].str()] = v == "+Inf" ? HUGE_VAL : std::stod(v);
  }
  return out;
}

double requests_total(const std::map<std::string, double> &m, const std::string &method, int code) {
  const auto it = m.find("wingbeat_http_requests_total{method=\"" + method + "\",code=\"" +
                         std::to_string(code) + "\"}");
  return it == m.end() ? 0 : it->second;
}

double succeeded_count(Client &c) {
  return static_cast<double>(all_pages(c, "/v1/runs?status=succeeded&limit=500", "runs").size());
}

TEST_F(ApiCatalog, MetricsInPrometheusText) {
  Client c = client();
  // something to count: a finished run and a 404
  const std::int64_t id = submit(c, tiny_spec());
  ASSERT_GT(id, 0);
  expect_problem(c.get("/v1/runs/999999"), 404);
  EXPECT_EQ(wait_terminal(c, id).value("status", ""), "succeeded");

  const double succeeded_before = succeeded_count(c);
  const Reply r = c.get("/metrics");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.media_type(), "text/plain");
  EXPECT_NE(r.header("Content-Type").find("version=0.0.4"), std::string::npos);
  std::set<std::string> typed;
  const auto m = samples(r.body, typed);
  for (const char *t : {"wingbeat_runs", "wingbeat_queue_depth", "wingbeat_run_duration_seconds",
                        "wingbeat_http_requests_total"})
    EXPECT_TRUE(typed.count(t)) << "no # TYPE for " << t;

  for (const char *st :
       {"queued", "running", "retry_wait", "succeeded", "failed", "cancelled", "timed_out"})
    EXPECT_TRUE(m.count("wingbeat_runs{state=\"" + std::string(st) + "\"}")) << st;
  // the run list agrees with the gauge
  const double succeeded = m.at("wingbeat_runs{state=\"succeeded\"}");
  EXPECT_GE(succeeded, 1);
  EXPECT_LE(succeeded_before, succeeded);
  EXPECT_LE(succeeded, succeeded_count(c));
  ASSERT_TRUE(m.count("wingbeat_queue_depth"));
  EXPECT_GE(m.at("wingbeat_queue_depth"), 0);

  // the run duration histogram: cumulative buckets ending in +Inf = _count
  std::vector<std::pair<double, double>> buckets; // le, count
  static const std::regex bucket(R"re(^wingbeat_run_duration_seconds_bucket\{le="([^"]+)"\}$)re");
  for (const auto &[k, v] : m) {
    std::smatch b;
    if (std::regex_match(k, b, bucket))
      buckets.push_back({b[1] == "+Inf" ? HUGE_VAL : std::stod(b[1]), v});
  }
  std::sort(buckets.begin(), buckets.end());
  ASSERT_GE(buckets.size(), 2u);
  EXPECT_EQ(buckets.back().first, HUGE_VAL);
  for (std::size_t i = 1; i < buckets.size(); ++i)
    EXPECT_GE(buckets[i].second, buckets[i - 1].second) << "le " << buckets[i].first;
  ASSERT_TRUE(m.count("wingbeat_run_duration_seconds_count"));
  ASSERT_TRUE(m.count("wingbeat_run_duration_seconds_sum"));
  EXPECT_EQ(buckets.back().second, m.at("wingbeat_run_duration_seconds_count"));
  EXPECT_GE(m.at("wingbeat_run_duration_seconds_count"), 1);
  EXPECT_GE(m.at("wingbeat_run_duration_seconds_sum"), 0);

  // HTTP requests by method and code
  for (const auto &[k, v] : m) {
    if (k.rfind("wingbeat_http_requests_total{", 0) == 0) {
      EXPECT_NE(k.find(",code=\""), std::string::npos) << k;
    }
  }
  const double get_404 = requests_total(m, "GET", 404);
  EXPECT_GE(get_404, 1);
  EXPECT_GE(requests_total(m, "POST", 202), 1);
  // the counter counts (the server counts a request after answering it: allow a moment)
  expect_problem(c.get("/v1/runs/999998"), 404);
  double later = -1;
  for (int i = 0; i < 40 && later < get_404 + 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(i ? 50 : 0));
    std::set<std::string> ignored;
    later = requests_total(samples(c.get("/metrics").body, ignored), "GET", 404);
  }
  EXPECT_EQ(later, get_404 + 1);
}

// Request lines with methods no route has are refused, and /metrics stays valid Prometheus
// text with a bounded set of method labels (a method is client input: G"ET would break the
// label quoting, X1, X2, ... would add a time series each). A server of its own: the odd
// lines it provokes would fail the other metrics test.
TEST(ApiMetrics, LabelsSurviveOddMethods) {
  TempDir dir("wb-http-metrics");
  ServerProcess server(dir.path / "data", {"--workers", "1"});
  Client c(server.port());
  for (const char *method : {"G\"ET", "X1", "X2", "X3", "get"}) {
    SCOPED_TRACE(method);
    const Reply r =
        raw_request(c.port(), std::string(method) + " /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                                    "Connection: close\r\n\r\n");
    EXPECT_GE(r.status, 400);
  }
  const Reply m = c.get("/metrics");
  ASSERT_EQ(m.status, 200);
  std::set<std::string> typed;
  const auto all = samples(m.body, typed); // fails on a line that is not a sample
  static const std::set<std::string> methods = {"GET",   "HEAD",    "POST",  "PUT",     "DELETE",
                                                "PATCH", "OPTIONS", "TRACE", "CONNECT", "other"};
  static const std::regex method_label(R"re(method="([^"]*)")re");
  for (const auto &line : split_lines(m.body)) {
    std::smatch mm;
    if (line.rfind("wingbeat_http_requests_total{", 0) == 0 &&
        std::regex_search(line, mm, method_label)) {
      EXPECT_TRUE(methods.count(mm[1])) << line;
    }
  }
}

// A second server asked for the port of a running one must not start: with SO_REUSEPORT
// (cpp-httplib's default socket options) both would listen and the kernel would split the
// connections between two databases.
TEST(ApiListen, SecondServerOnTheSamePortIsRefused) {
  ServerProcess &first = shared_server();
  TempDir other("wb-http-second");
  std::unique_ptr<ServerProcess> second;
  try {
    second = std::make_unique<ServerProcess>(
        other.path / "data",
        std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(first.port())});
  } catch (const std::runtime_error &) {
    return; // refused: right
  }
  ADD_FAILURE() << "a second wingbeat-server started on port " << first.port()
                << " while the first is listening there";
}

} // namespace
} // namespace wbtest::api

// HTTP tests of /v1/sweeps end to end with real engine runs: a 2 x 3 grid and a zip of three
// pairs over the blowfly preset, their counts and done flag, their member runs, the table
// (chosen fields, order, where filters, CSV) and the list; and the validation errors of a
// sweep submission (bad paths, zip lengths, too many members, invalid member values).
#include "http_support.hpp"

#include <algorithm>
#include <sstream>
#include <thread>

namespace wbtest::api {
namespace {

const std::string kFreq = "/kinematics/frequency_hz";
const std::string kBlades = "/simulation/blades";
const std::string kAmplitude = "/kinematics/phi/amplitude_deg";

// GET /v1/sweeps/{id} until done; the last document
std::vector<std::string> split(const std::string &s, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, sep))
    out.push_back(cell);
  return out;
}

class ApiSweeps : public SharedServerTest {
public:
  static void SetUpTestSuite() {
    SharedServerTest::SetUpTestSuite();
    Client c(shared_server().port());
    grid_reply_ = c.post("/v1/sweeps", grid_body());
    zip_reply_ = c.post("/v1/sweeps", zip_body());
    grid_id_ = grid_reply_.doc().value("id", -1);
    zip_id_ = zip_reply_.doc().value("id", -1);
    if (grid_id_ > 0)
      grid_ = wait_sweep_done(c, grid_id_);
    if (zip_id_ > 0)
      zip_ = wait_sweep_done(c, zip_id_);
  }
  static json grid_body() {
    return {
        {"base", tiny_spec()},
        {"mode", "grid"},
        {"parameters",
         {{{"path", kFreq}, {"values", {120, 150}}}, {{"path", kBlades}, {"values", {4, 5, 6}}}}}};
  }
  static json zip_body() {
    return {{"base", tiny_spec()},
            {"mode", "zip"},
            {"parameters",
             {{{"path", kFreq}, {"values", {100, 150, 200}}},
              {{"path", kAmplitude}, {"values", {120, 135, 150}}}}}};
  }

protected:
  void SetUp() override {
    ASSERT_GT(grid_id_, 0) << grid_reply_.body;
    ASSERT_GT(zip_id_, 0) << zip_reply_.body;
  }
  std::string table(std::int64_t id, const std::string &query = "") {
    return "/v1/sweeps/" + std::to_string(id) + "/table" + (query.empty() ? "" : "?" + query);
  }
  json table_rows(std::int64_t id, const std::string &query) {
    const Reply r = client().get(table(id, query));
    EXPECT_EQ(r.status, 200) << query << ": " << r.body.substr(0, 400);
    return r.doc().value("rows", json::array());
  }
  static std::vector<double> column(const json &rows, const std::string &field) {
    std::vector<double> out;
    for (const auto &row : rows)
      out.push_back(row.at(field).get<double>());
    return out;
  }

  static inline Reply grid_reply_, zip_reply_;
  static inline std::int64_t grid_id_ = -1, zip_id_ = -1;
  static inline json grid_, zip_;
};

TEST_F(ApiSweeps, SubmitAnswers202WithLocationAndTheSweep) {
  for (const Reply *r : {&grid_reply_, &zip_reply_}) {
    EXPECT_EQ(r->status, 202);
    json d = r->doc();
    EXPECT_EQ(r->header("Location"), "/v1/sweeps/" + std::to_string(d.value("id", -1)));
    EXPECT_EQ(d["links"]["self"], r->header("Location"));
    EXPECT_EQ(d["base"], tiny_spec());
  }
  EXPECT_EQ(grid_reply_.doc()["size"], 6);
  EXPECT_EQ(zip_reply_.doc()["size"], 3);
}

TEST_F(ApiSweeps, GridCountsByStateAndDone) {
  EXPECT_EQ(grid_["id"], grid_id_);
  EXPECT_EQ(grid_["mode"], "grid");
  EXPECT_EQ(grid_["size"], 6);
  EXPECT_EQ(grid_["done"], true);
  EXPECT_EQ(grid_["parameters"], grid_body()["parameters"]);
  ASSERT_TRUE(grid_["counts"].is_object());
  int total = 0;
  for (const char *st :
       {"queued", "running", "retry_wait", "succeeded", "failed", "cancelled", "timed_out"}) {
    ASSERT_TRUE(grid_["counts"].contains(st)) << st;
    total += grid_["counts"][st].get<int>();
  }
  EXPECT_EQ(total, 6);
  EXPECT_EQ(grid_["counts"]["succeeded"], 6) << grid_["counts"];
  const std::string self = "/v1/sweeps/" + std::to_string(grid_id_);
  EXPECT_EQ(grid_["links"]["table"], self + "/table");
  EXPECT_EQ(grid_["links"]["runs"], "/v1/runs?sweep=" + std::to_string(grid_id_));
}

TEST_F(ApiSweeps, GridMembersAreTheCartesianProduct) {
  Client c = client();
  json runs = all_pages(c, "/v1/runs?sweep=" + std::to_string(grid_id_) + "&limit=4", "runs");
  ASSERT_EQ(runs.size(), 6u);
  std::set<std::pair<int, int>> combos;
  std::set<int> indexes;
  for (auto &v : runs) {
    SCOPED_TRACE(v.dump().substr(0, 300));
    EXPECT_EQ(v["sweep"]["id"], grid_id_);
    EXPECT_EQ(v["sweep"]["href"], "/v1/sweeps/" + std::to_string(grid_id_));
    indexes.insert(v["sweep"]["index"].get<int>());
    combos.insert({v["parameters"][kFreq].get<int>(), v["parameters"][kBlades].get<int>()});
    EXPECT_EQ(v["status"], "succeeded");
    // the member really ran with its values
    json full = c.get(run_path(v["id"])).doc();
    EXPECT_EQ(full["summary"]["frequency_hz"].get<double>(), v["parameters"][kFreq].get<double>());
    EXPECT_EQ(full["summary"]["blades"], v["parameters"][kBlades]);
  }
  EXPECT_EQ(indexes, (std::set<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(combos, (std::set<std::pair<int, int>>{
                        {120, 4}, {120, 5}, {120, 6}, {150, 4}, {150, 5}, {150, 6}}));
}

TEST_F(ApiSweeps, ZipPairsItsLists) {
  EXPECT_EQ(zip_["mode"], "zip");
  EXPECT_EQ(zip_["size"], 3);
  EXPECT_EQ(zip_["done"], true);
  EXPECT_EQ(zip_["counts"]["succeeded"], 3) << zip_["counts"];
  json rows = table_rows(zip_id_, "fields=frequency_hz,stroke_amplitude_deg");
  ASSERT_EQ(rows.size(), 3u);
  const double freq[] = {100, 150, 200}, amp[] = {120, 135, 150};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(rows[i].dump());
    EXPECT_EQ(rows[i]["index"], i);
    EXPECT_EQ(rows[i][kFreq].get<double>(), freq[i]);
    EXPECT_EQ(rows[i][kAmplitude].get<double>(), amp[i]);
    EXPECT_DOUBLE_EQ(rows[i]["frequency_hz"].get<double>(), freq[i]);
    EXPECT_DOUBLE_EQ(rows[i]["stroke_amplitude_deg"].get<double>(), amp[i]);
  }
}

TEST_F(ApiSweeps, TableHasTheParametersAndTheChosenFields) {
  Client c = client();
  const Reply r = c.get(table(grid_id_, "fields=vertical_force_mean_N,total_power_mean_W"));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.media_type(), "application/json");
  json d = r.doc();
  EXPECT_EQ(d["sweep_id"], grid_id_);
  EXPECT_EQ(d["columns"], json({"index", "run_id", "status", kFreq, kBlades,
                                "vertical_force_mean_N", "total_power_mean_W"}));
  ASSERT_EQ(d["rows"].size(), 6u);
  for (int i = 0; i < 6; ++i) {
    json &row = d["rows"][i];
    SCOPED_TRACE(row.dump());
    EXPECT_EQ(row["index"], i); // ordered by index by default
    EXPECT_EQ(row["status"], "succeeded");
    EXPECT_EQ(row[kFreq], i < 3 ? 120 : 150);
    EXPECT_EQ(row[kBlades], 4 + i % 3);
    // the values are those of the member's summary
    json summary = c.get(run_path(row["run_id"])).doc()["summary"];
    for (const char *f : {"vertical_force_mean_N", "total_power_mean_W"}) {
      ASSERT_TRUE(row[f].is_number()) << f;
      EXPECT_NEAR(row[f].get<double>(), summary[f].get<double>(),
                  1e-12 * std::abs(summary[f].get<double>()))
          << f;
    }
  }
  // a field no summary has is null, not an error
  json unknown = table_rows(grid_id_, "fields=no_such_output");
  ASSERT_EQ(unknown.size(), 6u);
  EXPECT_TRUE(unknown[0]["no_such_output"].is_null());
}

TEST_F(ApiSweeps, TableWithoutFieldsHasTheWholeSummary) {
  Client c = client();
  json d = c.get(table(grid_id_)).doc();
  json summary = c.get(run_path(d["rows"][0]["run_id"])).doc()["summary"];
  ASSERT_TRUE(summary.is_object());
  json &cols = d["columns"];
  for (auto it = summary.begin(); it != summary.end(); ++it)
    EXPECT_NE(std::find(cols.begin(), cols.end(), it.key()), cols.end()) << it.key();
  EXPECT_EQ(cols.size(), 5 + summary.size());
}

TEST_F(ApiSweeps, TableOrder) {
  json down = table_rows(grid_id_, "fields=vertical_force_mean_N&order=-vertical_force_mean_N");
  ASSERT_EQ(down.size(), 6u);
  const auto forces = column(down, "vertical_force_mean_N");
  EXPECT_TRUE(std::is_sorted(forces.rbegin(), forces.rend()));
  EXPECT_GT(forces.front(), forces.back()); // the sweep changes the force
  const auto up =
      column(table_rows(grid_id_, "fields=vertical_force_mean_N&order=vertical_force_mean_N"),
             "vertical_force_mean_N");
  EXPECT_TRUE(std::is_sorted(up.begin(), up.end()));
  // by a parameter, descending, ties by index
  json by_blades = table_rows(grid_id_, "order=-" + url_encode(kBlades) + "&fields=blades");
  ASSERT_EQ(by_blades.size(), 6u);
  std::vector<int> blades, index;
  for (auto &row : by_blades) {
    blades.push_back(row[kBlades]);
    index.push_back(row["index"]);
  }
  EXPECT_EQ(blades, (std::vector<int>{6, 6, 5, 5, 4, 4}));
  EXPECT_EQ(index, (std::vector<int>{2, 5, 1, 4, 0, 3}));
  json by_run = table_rows(grid_id_, "order=-run_id&fields=blades");
  ASSERT_EQ(by_run.size(), 6u);
  EXPECT_EQ(by_run[0]["index"], 5);
}

TEST_F(ApiSweeps, TableWhereFilters) {
  json all = table_rows(grid_id_, "fields=vertical_force_mean_N");
  std::vector<double> forces = column(all, "vertical_force_mean_N");
  std::sort(forces.begin(), forces.end());
  ASSERT_EQ(forces.size(), 6u);
  ASSERT_LT(forces[2], forces[3]);
  const double mid = (forces[2] + forces[3]) / 2;
  const std::string f = "fields=vertical_force_mean_N&where=";
  const struct {
    std::string where;
    std::size_t rows;
  } cases[] = {
      {"vertical_force_mean_N>" + json(mid).dump(), 3},
      {"vertical_force_mean_N<=" + json(mid).dump(), 3},
      {"vertical_force_mean_N>" + json(forces[5]).dump(), 0},
      {"vertical_force_mean_N>=" + json(forces[5]).dump(), 1},
      {kFreq + "=150", 3},
      {kFreq + "!=150", 3},
      {kBlades + ">=5", 4},
      {kFreq + "=150;" + kBlades + ">=5", 2},
      {"status=succeeded", 6},
      {"status!=succeeded", 0},
      {"index<2", 2},
      {"frequency_hz=120", 3},
  };
  for (const auto &k : cases) {
    SCOPED_TRACE(k.where);
    json rows = table_rows(grid_id_, f + url_encode(k.where));
    EXPECT_EQ(rows.size(), k.rows) << rows.dump().substr(0, 400);
  }
  // the rows kept are the right ones
  for (auto row : table_rows(grid_id_, f + url_encode(kFreq + "=150;" + kBlades + ">=5"))) {
    EXPECT_EQ(row[kFreq], 150);
    EXPECT_GE(row[kBlades].get<int>(), 5);
  }
}

TEST_F(ApiSweeps, TableAsCsv) {
  Client c = client();
  const std::string q = "fields=vertical_force_mean_N,total_power_mean_W";
  json d = c.get(table(grid_id_, q)).doc();
  const Reply r = c.get(table(grid_id_, q + "&format=csv"));
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  EXPECT_EQ(r.media_type(), "text/csv");
  std::vector<std::string> lines = split(r.body, '\n');
  ASSERT_EQ(lines.size(), 7u) << r.body;
  std::string header;
  for (const auto &col : d["columns"])
    header += (header.empty() ? "" : ",") + col.get<std::string>();
  EXPECT_EQ(lines[0], header);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    SCOPED_TRACE(lines[i]);
    const auto cells = split(lines[i], ',');
    ASSERT_EQ(cells.size(), d["columns"].size());
    json &row = d["rows"][i - 1];
    EXPECT_EQ(cells[0], row["index"].dump());
    EXPECT_EQ(cells[1], row["run_id"].dump());
    EXPECT_EQ(cells[2], "succeeded");
    for (std::size_t k = 3; k < cells.size(); ++k) {
      const std::string col = d["columns"][k];
      EXPECT_DOUBLE_EQ(std::stod(cells[k]), row[col].get<double>()) << col;
    }
  }
}

TEST_F(ApiSweeps, TableRejectsBadQueries) {
  Client c = client();
  const std::vector<std::string> queries = {"where=" + url_encode("garbage"),
                                            "where=" + url_encode("a<"),
                                            "where=" + url_encode("=5"),
                                            "where=" + url_encode("bad field=1"),
                                            "where=" + url_encode("x;y"),
                                            "order=" + url_encode("bad field"),
                                            "order=-",
                                            "order=" + url_encode("x'y"),
                                            "fields=" + url_encode("bad$field"),
                                            "fields=" + url_encode("a,b c"),
                                            "format=xml",
                                            "where=" + url_encode(std::string(400, 'a') + "=1")};
  for (const auto &q : queries) {
    SCOPED_TRACE(q);
    expect_problem(c.get(table(grid_id_, q)), 400);
  }
  expect_problem(c.get("/v1/sweeps/999999/table"), 404);
  expect_problem(c.get("/v1/sweeps/0"), 404);
}

TEST_F(ApiSweeps, ListNewestFirstWithPages) {
  Client c = client();
  const Reply r = c.get("/v1/sweeps");
  ASSERT_EQ(r.status, 200);
  json list = r.doc()["sweeps"];
  const auto ids = ids_of(list);
  EXPECT_TRUE(std::is_sorted(ids.rbegin(), ids.rend()));
  EXPECT_NE(std::find(ids.begin(), ids.end(), grid_id_), ids.end());
  EXPECT_NE(std::find(ids.begin(), ids.end(), zip_id_), ids.end());
  for (auto &s : list) {
    SCOPED_TRACE(s.dump().substr(0, 200));
    EXPECT_FALSE(s.contains("base"));
    EXPECT_TRUE(s["counts"].is_object());
    EXPECT_TRUE(s["size"].is_number());
    EXPECT_TRUE(s["done"].is_boolean());
  }
  EXPECT_EQ(ids_of(all_pages(c, "/v1/sweeps?limit=1", "sweeps")), ids);
  for (const char *q : {"limit=0", "limit=abc", "limit=100000", "cursor=abc"}) {
    SCOPED_TRACE(q);
    expect_problem(c.get(std::string("/v1/sweeps?") + q), 400);
  }
}

// A swept path is any JSON pointer, so its table column must show its values whatever the
// characters of its member names (here a quote, in the free-form "sources" object).
TEST_F(ApiSweeps, TableShowsTheValuesOfAnyPointer) {
  Client c = client();
  const std::string path = "/sources/note \"x\"";
  const Reply r =
      c.post("/v1/sweeps", json{{"base", tiny_spec()},
                                {"parameters", {{{"path", path}, {"values", {"a", "b"}}}}}});
  if (r.status == 422) { // refusing such a path is fine too
    expect_problem(r, 422, "/parameters/0/path");
    return;
  }
  ASSERT_EQ(r.status, 202) << r.body;
  const std::int64_t id = r.doc()["id"];
  wait_sweep_done(c, id);
  json rows = table_rows(id, "fields=blades");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][path], "a") << rows.dump();
  EXPECT_EQ(rows[1][path], "b") << rows.dump();
  const std::string csv = c.get(table(id, "fields=blades&format=csv")).body;
  EXPECT_NE(csv.find("\n0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",a,"), std::string::npos) << csv;
}

// ------------------------------------------------------------------ validation

json array_of(std::initializer_list<json> items) {
  json a = json::array();
  for (const auto &x : items)
    a.push_back(x);
  return a;
}
json sweep_of(std::initializer_list<json> parameters, const std::string &mode = "grid") {
  return {{"base", tiny_spec()}, {"mode", mode}, {"parameters", array_of(parameters)}};
}
json param_with(const std::string &path, const json &values) {
  return {{"path", path}, {"values", values}};
}
json param(const std::string &path, std::initializer_list<json> values) {
  return param_with(path, array_of(values));
}

TEST_F(ApiSweeps, InvalidSweepsAre422AndCreateNothing) {
  Client c = client();
  const std::size_t sweeps_before = c.get("/v1/sweeps?limit=500").doc()["sweeps"].size();
  const std::size_t runs_before = c.get("/v1/runs?limit=500").doc()["runs"].size();

  json bad_base = sweep_of({param(kFreq, {100})});
  bad_base["base"]["simulation"]["blades"] = -5;
  json no_base = sweep_of({param(kFreq, {100})});
  no_base.erase("base");
  json extra = sweep_of({param(kFreq, {100})});
  extra["bogus"] = true;
  json param_extra = sweep_of({param(kFreq, {100})});
  param_extra["parameters"][0]["step"] = 1;
  json bad_limit = sweep_of({param(kFreq, {100})});
  bad_limit["time_limit_s"] = -1;
  expect_refused(
      c, "/v1/sweeps",
      {
          {"path without a slash", sweep_of({param("kinematics/frequency_hz", {100})}),
           "/parameters/0/path"},
          {"path not a string", sweep_of({json{{"path", 7}, {"values", array_of({1})}}}),
           "/parameters/0/path"},
          {"bad ~ escape", sweep_of({param("/kinematics/~2", {1})}), "/parameters/0/path"},
          {"a preset that is not a name", sweep_of({param("/preset", {"musca-engels", 7})}),
           "/parameters/0/values/1"},
          {"an unknown preset", sweep_of({param("/preset", {"musca-engels", "no-such-insect"})}),
           "/parameters/0/values/1"},
          {"inside the preset", sweep_of({param("/preset/x", {"a"})}), "/parameters/0/path"},
          {"a path twice", sweep_of({param(kFreq, {100}), param(kFreq, {150})}),
           "/parameters/1/path"},
          {"no values", sweep_of({param(kFreq, {})}), "/parameters/0/values"},
          {"values not a list", sweep_of({param_with(kFreq, 100)}), "/parameters/0/values"},
          {"no parameters", sweep_of({}), "/parameters"},
          {"five parameters",
           sweep_of({param(kFreq, {1}), param(kBlades, {1}), param(kAmplitude, {1}),
                     param("/simulation/cycles", {1}), param("/aero/magnus", {false})}),
           "/parameters"},
          {"zip lengths differ",
           sweep_of({param(kFreq, {100, 150, 200}), param(kBlades, {4, 5})}, "zip"),
           "/parameters/1/values"},
          {"grid over the limit (16 > 12)",
           sweep_of({param(kFreq, {1, 2, 3, 4}), param(kBlades, {1, 2, 3, 4})}), "/parameters"},
          {"zip over the limit (13 > 12)",
           sweep_of({param(kFreq, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13})}, "zip"),
           "/parameters"},
          {"unknown mode", sweep_of({param(kFreq, {100})}, "diagonal"), "/mode"},
          {"no base", no_base, "/base"},
          {"invalid base", bad_base, "/base/simulation/blades"},
          {"unknown member", extra, "/bogus"},
          {"unknown parameter member", param_extra, "/parameters/0/step"},
          {"time limit", bad_limit, "/time_limit_s"},
          {"file value",
           sweep_of({param("/kinematics/phi", {{{"type", "table"}, {"file", "a.csv"}}})}),
           "/parameters/0/values/0"},
          {"not an object", json::array(), ""},
      });
  // an invalid value of one member: the error names the member (and the pointer it set)
  for (const json &values : {json{150, -5}, json{150, "fast"}}) {
    SCOPED_TRACE(values.dump());
    const Reply r = c.post("/v1/sweeps", sweep_of({param_with(kFreq, values)}));
    expect_problem(r, 422);
    bool named = false;
    for (const auto &e : r.doc().value("errors", json::array())) {
      const std::string path = e.value("path", ""), msg = e.value("message", "");
      named = named || path.rfind("/parameters/0/values/1", 0) == 0 ||
              (msg.find("member 1") != std::string::npos && path == kFreq);
    }
    EXPECT_TRUE(named) << r.body;
  }
  // a member too coarse for the blowfly's stroke reversal (a physics error)
  const Reply coarse =
      c.post("/v1/sweeps", sweep_of({param("/simulation/steps_per_cycle", {80, 10})}));
  expect_problem(coarse, 422);
  EXPECT_NE(coarse.body.find("member 1"), std::string::npos) << coarse.body;
  expect_problem(c.post("/v1/sweeps", std::string("{\"base\":")), 400);
  // all or nothing
  EXPECT_EQ(c.get("/v1/sweeps?limit=500").doc()["sweeps"].size(), sweeps_before);
  EXPECT_EQ(c.get("/v1/runs?limit=500").doc()["runs"].size(), runs_before);
}

} // namespace
} // namespace wbtest::api

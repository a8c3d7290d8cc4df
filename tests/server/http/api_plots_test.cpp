// HTTP tests of plots (docs/API.md "Plots") and of POST /v1/validate against the real server:
// a succeeded run stores its standard plots as PNG artifacts; other sizes, cycles and
// quantities are rendered on request and cached; sweeps plot a summary value against their
// parameters; bad options are problem+json with /query pointers.
#include "http_support.hpp"
#include "support/common.hpp"

namespace wbtest::api {
namespace {

class ApiPlots : public SharedServerTest {};

using wbtest::is_png;

// width and height from the PNG's IHDR chunk
std::pair<int, int> png_size(const std::string &b) {
  auto be32 = [&](std::size_t at) {
    return int((unsigned char)b[at]) << 24 | int((unsigned char)b[at + 1]) << 16 |
           int((unsigned char)b[at + 2]) << 8 | int((unsigned char)b[at + 3]);
  };
  return b.size() < 24 ? std::pair{0, 0} : std::pair{be32(16), be32(20)};
}

std::int64_t succeeded_run(Client &c, json spec = tiny_spec()) {
  const std::int64_t id = submit(c, spec);
  const json v = wait_terminal(c, id);
  EXPECT_EQ(v.value("status", ""), "succeeded") << v.dump().substr(0, 400);
  return id;
}

TEST_F(ApiPlots, SucceededRunStoresItsStandardPlotsAsArtifacts) {
  Client c = client();
  const std::int64_t id = succeeded_run(c);
  const json arts = c.get(run_path(id) + "/artifacts").doc()["artifacts"];
  std::map<std::string, json> by_name;
  for (const auto &a : arts)
    by_name[a["name"].get<std::string>()] = a;
  for (const char *name :
       {"plot_kinematics.png", "plot_forces.png", "plot_power.png", "plot_stroke.png"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(by_name.count(name)) << arts.dump().substr(0, 600);
    const json &a = by_name[name];
    EXPECT_EQ(a["media_type"], "image/png");
    const Reply r = c.get(a["href"].get<std::string>());
    ASSERT_EQ(r.status, 200);
    EXPECT_TRUE(is_png(r.body));
    EXPECT_EQ(r.body.size(), a["size"].get<std::size_t>());
    EXPECT_EQ(sha256_hex(r.body), a["sha256"]);
    EXPECT_EQ(png_size(r.body), (std::pair{1200, 800}));
  }
}

TEST_F(ApiPlots, OutputPlotsFalseStoresNoPlotsButTheyCanBeRequested) {
  Client c = client();
  json spec = tiny_spec();
  spec["output"] = {{"plots", false}};
  const std::int64_t id = succeeded_run(c, spec);
  const json arts = c.get(run_path(id) + "/artifacts").doc(); // kept: the loop reads into it
  for (const auto &a : arts["artifacts"])
    EXPECT_EQ(a["name"].get<std::string>().rfind("plot_", 0), std::string::npos) << a;
  const json list = c.get(run_path(id) + "/plots").doc();
  ASSERT_EQ(list["plots"].size(), 4u) << list.dump().substr(0, 400);
  for (const auto &p : list["plots"])
    EXPECT_TRUE(p["artifact"].is_null());
  const Reply r = c.get(run_path(id) + "/plots/forces.png");
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  EXPECT_TRUE(is_png(r.body));
}

TEST_F(ApiPlots, ListNamesPlotsQuantitiesWithUnitsAndOptions) {
  Client c = client();
  const std::int64_t id = succeeded_run(c);
  const Reply r = c.get(run_path(id) + "/plots");
  ASSERT_EQ(r.status, 200);
  const json d = r.doc();
  EXPECT_EQ(d["run_id"], id);
  std::set<std::string> names;
  for (const auto &p : d["plots"]) {
    names.insert(p["name"].get<std::string>());
    EXPECT_FALSE(p["title"].get<std::string>().empty());
    EXPECT_EQ(p["href"], run_path(id) + "/plots/" + p["name"].get<std::string>() + ".png");
    EXPECT_TRUE(p["artifact"].is_string());
  }
  EXPECT_EQ(names, (std::set<std::string>{"forces", "kinematics", "power", "stroke"}));
  bool phi = false;
  for (const auto &q : d["quantities"])
    if (q["name"] == "phi_deg") {
      phi = true;
      EXPECT_EQ(q["unit"], "deg");
    }
  EXPECT_TRUE(phi);
  EXPECT_TRUE(d["options"].contains("cycles"));
}

TEST_F(ApiPlots, OptionsRenderOnRequestAndAreCached) {
  Client c = client();
  const std::int64_t id = succeeded_run(c);
  const std::string target =
      run_path(id) +
      "/plots/kinematics.png?width=640&height=400&cycles=3&quantities=phi_deg,eta_deg";
  const Reply a = c.get(target);
  ASSERT_EQ(a.status, 200) << a.body.substr(0, 300);
  EXPECT_EQ(a.media_type(), "image/png");
  EXPECT_EQ(png_size(a.body), (std::pair{640, 400}));
  const Reply b = c.get(target);
  ASSERT_EQ(b.status, 200);
  EXPECT_EQ(a.body, b.body); // deterministic, and the second came from the cache
  EXPECT_EQ(a.header("ETag"), b.header("ETag"));
  EXPECT_NE(c.get(run_path(id) + "/plots/kinematics.png?width=640&height=400").body, a.body);
  // the standard size answers the stored artifact
  const Reply std_plot = c.get(run_path(id) + "/plots/power.png");
  const Reply art = c.get(run_path(id) + "/artifacts/plot_power.png");
  ASSERT_EQ(std_plot.status, 200);
  EXPECT_EQ(std_plot.body, art.body);
  const std::string metrics = c.get("/metrics").body;
  EXPECT_NE(metrics.find("wingbeat_plot_cache_hits_total"), std::string::npos);
}

TEST_F(ApiPlots, ETagRevalidationAnswers304) {
  Client c = client();
  const std::int64_t id = succeeded_run(c);
  for (const std::string &target :
       {run_path(id) + "/plots/forces.png", run_path(id) + "/plots/forces.png?width=500"}) {
    SCOPED_TRACE(target);
    const Reply first = c.get(target);
    ASSERT_EQ(first.status, 200);
    const std::string etag = first.header("ETag");
    EXPECT_EQ(etag, "\"" + sha256_hex(first.body) + "\"");
    const Reply again = c.get(target, {{"If-None-Match", etag}});
    EXPECT_EQ(again.status, 304);
    EXPECT_TRUE(again.body.empty());
    EXPECT_EQ(c.get(target, {{"If-None-Match", "\"other\""}}).status, 200);
  }
}

TEST_F(ApiPlots, TheStrokeDiagramRefusesOptionsItWouldIgnore) {
  Client c = client();
  const std::int64_t id = succeeded_run(c);
  expect_problem(c.get(run_path(id) + "/plots/stroke.png?quantities=phi_deg"), 400,
                 "/query/quantities");
  expect_problem(c.get(run_path(id) + "/plots/stroke.png?cycles=2"), 400, "/query/cycles");
  EXPECT_EQ(c.get(run_path(id) + "/plots/stroke.png?width=600&height=400").status, 200);
}

TEST_F(ApiPlots, BadOptionsAreProblemsWithQueryPointers) {
  Client c = client();
  const std::int64_t id = succeeded_run(c);
  const std::string base = run_path(id) + "/plots/";
  expect_problem(c.get(base + "forces.png?width=10"), 400, "/query/width");
  expect_problem(c.get(base + "forces.png?height=abc"), 400, "/query/height");
  expect_problem(c.get(base + "forces.png?cycles=0"), 400, "/query/cycles");
  expect_problem(c.get(base + "forces.png?cycles=21"), 400, "/query/cycles");
  expect_problem(c.get(base + "forces.png?quantities=no_such_column"), 400, "/query/quantities/0");
  expect_problem(c.get(base + "forces.png?quantities=force_z_N,phi_deg"), 400,
                 "/query/quantities/1");
  expect_problem(c.get(base + "forces.png?quantities=a%22b"), 400, "/query/quantities/0");
  expect_problem(c.get(base + "nope.png"), 404);
  expect_problem(c.get("/v1/runs/999999/plots"), 404);
  expect_problem(c.get("/v1/runs/999999/plots/forces.png?width=300"), 404);
}

TEST_F(ApiPlots, PlotsOfAnUnfinishedOrFailedRunAreConflicts) {
  Client c = client();
  // a chord longer than the wing fails validation before queueing, so use a cancelled run
  json spec = tiny_spec();
  const Reply r = c.post("/v1/runs", json{{"spec", spec}, {"priority", -100}});
  ASSERT_EQ(r.status, 202);
  const std::int64_t id = r.doc()["id"];
  c.post(run_path(id) + "/cancel", "", "application/json");
  const json v = wait_terminal(c, id);
  if (v["status"] != "succeeded") { // cancelled before it ran
    expect_problem(c.get(run_path(id) + "/plots"), 409);
    expect_problem(c.get(run_path(id) + "/plots/forces.png?width=300"), 409);
  }
}

TEST_F(ApiPlots, SweepPlotsLinesAndMap) {
  Client c = client();
  const json body = {{"base", tiny_spec()},
                     {"parameters",
                      {{{"path", "/kinematics/frequency_hz"}, {"values", {120, 150, 180}}},
                       {{"path", "/simulation/blades"}, {"values", {4, 6}}}}},
                     {"mode", "grid"}};
  const Reply s = c.post("/v1/sweeps", body);
  ASSERT_EQ(s.status, 202) << s.body.substr(0, 400);
  const std::int64_t sid = s.doc()["id"];
  const std::string sweep = "/v1/sweeps/" + std::to_string(sid);
  const auto t0 = Clock::now();
  while (!c.get(sweep).doc().value("done", false) && seconds_since(t0) < 120)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(c.get(sweep).doc().value("done", false));
  const Reply lines = c.get(sweep + "/plot.png?y=total_power_mean_W&width=800&height=500");
  ASSERT_EQ(lines.status, 200) << lines.body.substr(0, 300);
  EXPECT_TRUE(is_png(lines.body));
  EXPECT_EQ(png_size(lines.body), (std::pair{800, 500}));
  const Reply map = c.get(sweep + "/plot.png?kind=map&width=600&height=400");
  ASSERT_EQ(map.status, 200) << map.body.substr(0, 300);
  EXPECT_NE(map.body, lines.body);
  const Reply swapped =
      c.get(sweep +
            "/plot.png?x=/simulation/blades&series=/kinematics/frequency_hz&width=600&height=400");
  ASSERT_EQ(swapped.status, 200) << swapped.body.substr(0, 300);
  expect_problem(c.get(sweep + "/plot.png?x=/kinematics/nope"), 400, "/query/x");
  expect_problem(c.get(sweep + "/plot.png?y=no_such_value_N"), 400, "/query/y");
  expect_problem(c.get(sweep + "/plot.png?y=a%2Cb"), 400, "/query/y/0");
  // a finished sweep's plot revalidates (no-cache) and answers 304 to its ETag
  EXPECT_EQ(lines.header("Cache-Control"), "private, max-age=3600");
  EXPECT_EQ(c.get(sweep + "/plot.png?y=total_power_mean_W&width=800&height=500",
                  {{"If-None-Match", lines.header("ETag")}})
                .status,
            304);
  expect_problem(c.get(sweep + "/plot.png?kind=pie"), 400, "/query/kind");
  expect_problem(c.get(sweep + "/plot.png?width=5"), 400, "/query/width");
  expect_problem(c.get("/v1/sweeps/999999/plot.png"), 404);
}

TEST_F(ApiPlots, ValidateAnswersTheResolvedSpecWithoutQueueing) {
  Client c = client();
  const auto before = c.get("/v1/runs?limit=1").doc()["runs"];
  const Reply ok = c.post("/v1/validate", tiny_spec(7));
  ASSERT_EQ(ok.status, 200) << ok.body.substr(0, 300);
  const json d = ok.doc();
  EXPECT_EQ(d["valid"], true);
  EXPECT_EQ(d["resolved"]["simulation"]["blades"], 7);
  EXPECT_GT(d["work_blade_element_evaluations_max"].get<double>(), 0);
  EXPECT_EQ(c.get("/v1/runs?limit=1").doc()["runs"], before); // nothing queued
  // an envelope: errors point into the body, under /spec
  json bad = tiny_spec();
  bad["simulation"]["blades"] = 0;
  expect_problem(c.post("/v1/validate", json{{"spec", bad}}), 422, "/spec/simulation/blades");
  expect_problem(c.post("/v1/validate", bad), 422, "/simulation/blades");
  expect_problem(c.post("/v1/validate", json{{"spec", tiny_spec()}, {"time_limit_s", -1}}), 422,
                 "/time_limit_s");
  expect_problem(c.post("/v1/validate", "{", "application/json"), 400);
}

} // namespace
} // namespace wbtest::api

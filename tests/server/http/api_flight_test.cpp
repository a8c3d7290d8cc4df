// HTTP tests of the flight-dynamics and pitch-control runs (docs/API.md "Flight and control
// results") against the real server: a stability run and a linear control run with their
// `analysis` member and plot artifacts, a free-flight run's response plots, a sweep over a
// non-dimensional gain as a /table, specs that do not fit (422 at the member) and a trim that
// cannot exist (failed, with the reason; on a server of its own).
#include "http_support.hpp"
#include "support/common.hpp"

#include <algorithm>
#include <thread>

namespace wbtest::api::flight {
namespace {

class ApiFlight : public SharedServerTest {};

using wbtest::is_png;

json stability_spec() {
  return {{"preset", "hawkmoth-hover-stability"},
          {"flight", {{"samples_per_cycle", 64}, {"step_study", {0.02}}}}};
}

json linear_spec() {
  return {{"preset", "hawkmoth-pitch-control"},
          {"control",
           {{"map",
             {{"K_theta_plus", {{"min", 0}, {"max", 3}, {"points", 11}}},
              {"K_thetadot_plus", {{"min", 0}, {"max", 3}, {"points", 11}}}}}}}};
}

// a run that must succeed: its id (after a test failure when it did not)
std::int64_t succeeded(Client &c, const json &spec) {
  const std::int64_t id = submit(c, spec);
  const json v = wait_terminal(c, id);
  EXPECT_EQ(v.value("status", ""), "succeeded") << v.dump().substr(0, 600);
  return id;
}

std::vector<std::string> listed_plots(Client &c, std::int64_t id) {
  std::vector<std::string> out;
  const Reply r = c.get(run_path(id) + "/plots");
  EXPECT_EQ(r.status, 200) << r.body.substr(0, 300);
  for (const auto &p : r.doc().value("plots", json::array())) {
    out.push_back(p.value("name", ""));
    EXPECT_FALSE(p.value("title", "").empty()) << p.dump();
    // the worker rendered it as an artifact
    EXPECT_TRUE(p["artifact"].is_string()) << p.dump();
  }
  return out;
}

// every listed plot is a stored PNG artifact, and renders on request at another size
void expect_plot_artifacts(Client &c, std::int64_t id, const std::vector<std::string> &names) {
  std::set<std::string> artifacts;
  for (const auto &a : c.get(run_path(id) + "/artifacts").doc().value("artifacts", json::array()))
    artifacts.insert(a.value("name", ""));
  for (const auto &n : names) {
    SCOPED_TRACE(n);
    EXPECT_TRUE(artifacts.count("plot_" + n + ".png"));
    const Reply a = c.get(run_path(id) + "/artifacts/plot_" + n + ".png");
    EXPECT_EQ(a.status, 200);
    EXPECT_TRUE(is_png(a.body));
    const Reply r = c.get(run_path(id) + "/plots/" + n + ".png?width=600&height=400");
    EXPECT_EQ(r.status, 200) << r.body.substr(0, 300);
    EXPECT_EQ(r.media_type(), "image/png");
    EXPECT_TRUE(is_png(r.body));
  }
}

bool square(const json &m, std::size_t n) {
  if (!m.is_array() || m.size() != n)
    return false;
  for (const auto &row : m)
    if (!row.is_array() || row.size() != n)
      return false;
  return true;
}

TEST_F(ApiFlight, StabilityRunHasItsAnalysisAndPlots) {
  Client c = client();
  const std::int64_t id = succeeded(c, stability_spec());
  const Reply r = c.get(run_path(id) + "/result");
  ASSERT_EQ(r.status, 200);
  const json res = r.doc();
  ASSERT_TRUE(res.contains("analysis")) << res.dump().substr(0, 400);
  const json &an = res["analysis"];
  EXPECT_EQ(an["kind"], "stability");
  EXPECT_EQ(an["trim"]["trimmed"], true);
  EXPECT_TRUE(an["trim"]["controls"].contains("stroke_amplitude_deg"));
  const json &lon = an["stability"]["longitudinal"];
  EXPECT_EQ(lon["derivatives"].size(), 9u);
  for (const char *d : {"X_u", "Z_w", "M_q"}) {
    EXPECT_TRUE(lon["derivatives"][d]["value"].is_number()) << d;
    EXPECT_TRUE(lon["derivatives"][d]["unit"].is_string()) << d;
  }
  EXPECT_TRUE(square(lon["A"], 4));
  EXPECT_TRUE(lon["B"]["matrix"].is_array());
  ASSERT_FALSE(lon["modes"].empty());
  const json &ev = lon["modes"][0]["eigenvalue_per_s"]; // complex numbers are [re, im]
  EXPECT_TRUE(ev.is_array() && ev.size() == 2 && ev[0].is_number());
  EXPECT_EQ(lon["pole_loci"].size(), 9u);
  EXPECT_TRUE(an["stability"].contains("lateral"));
  EXPECT_EQ(an["stability"]["step_study"].size(), 1u);
  EXPECT_TRUE(res["tables"].contains("pole_loci"));
  EXPECT_FALSE(res.contains("time_series"));
  EXPECT_TRUE(res["summary"]["longitudinal_max_real_per_s"].is_number());
  // the run view carries the summary too
  EXPECT_TRUE(c.get(run_path(id)).doc()["summary"].contains("X_u_N_s_per_m"));

  const auto names = listed_plots(c, id);
  EXPECT_EQ(names, (std::vector<std::string>{"eigenvalues", "pole_loci"}));
  expect_plot_artifacts(c, id, names);
  // the quasi-steady plots are not plots of this run; a control plot has no data here
  expect_problem(c.get(run_path(id) + "/plots/kinematics.png"), 404);
  expect_problem(c.get(run_path(id) + "/plots/stability_map.png"), 409, "/analysis/stability_map");
  // the plots of an analysis take no quantities
  expect_problem(c.get(run_path(id) + "/plots/eigenvalues.png?quantities=t_s"), 400,
                 "/query/quantities");
}

TEST_F(ApiFlight, ControlLinearRunHasItsModesMapAndPlots) {
  Client c = client();
  const std::int64_t id = succeeded(c, linear_spec());
  const json res = c.get(run_path(id) + "/result").doc();
  const json &an = res["analysis"];
  EXPECT_EQ(an["kind"], "linear");
  EXPECT_TRUE(square(an["A"], 4));
  EXPECT_EQ(an["closed_loop_modes"].size(), 3u);
  EXPECT_FALSE(an["open_loop_modes"].empty());
  EXPECT_EQ(an["model"]["K_theta"]["unit"], "N m/rad");
  EXPECT_TRUE(an["model"]["K_theta"]["plus"].is_number());
  EXPECT_EQ(an["stability_map"]["K_theta_plus"].size(), 11u);
  EXPECT_EQ(an["stability_map"]["max_real_per_s"].size(), 11u);
  EXPECT_EQ(an["stability_map"]["max_real_per_s"][0].size(), 11u);
  // seed 003 Table 4: stable closed loop (mode 1 neutral, the rest decaying), unstable open loop
  EXPECT_EQ(res["summary"]["closed_loop_stable"], 1);
  EXPECT_EQ(res["summary"]["open_loop_stable"], 0);
  EXPECT_NEAR(res["summary"]["closed_loop_max_real_per_s"].get<double>(), -8.6, 0.5);

  const auto names = listed_plots(c, id);
  EXPECT_EQ(names, (std::vector<std::string>{"eigenvalues", "stability_map"}));
  expect_plot_artifacts(c, id, names);
  expect_problem(c.get(run_path(id) + "/plots/stability_map.png?cycles=2"), 400, "/query/cycles");
  expect_problem(c.get(run_path(id) + "/plots/pole_loci.png"), 409,
                 "/analysis/stability/longitudinal/pole_loci");
}

TEST_F(ApiFlight, FreeFlightResponsePlots) {
  Client c = client();
  const std::int64_t id =
      succeeded(c, {{"preset", "fruitfly-free-flight"},
                    {"flight", {{"samples_per_cycle", 64}, {"free_flight", {{"cycles", 3}}}}},
                    {"simulation", {{"steps_per_cycle", 40}}}});
  const json full = c.get(run_path(id) + "/artifacts/result.json").doc();
  ASSERT_TRUE(full.contains("time_series"));
  EXPECT_EQ(full["analysis"]["kind"], "free_flight");
  for (const char *col : {"t_s", "cycle", "u_m_s", "w_m_s", "q_deg_s", "theta_deg"})
    EXPECT_TRUE(full["time_series"]["columns"].contains(col)) << col;
  const auto names = listed_plots(c, id);
  EXPECT_EQ(names, (std::vector<std::string>{"response", "response_attitude", "response_rates"}));
  expect_plot_artifacts(c, id, names);
  const json list = c.get(run_path(id) + "/plots").doc();
  EXPECT_EQ(list["plots"][0]["quantities"], (json{"u_m_s", "w_m_s"}));
  // other columns of one unit on request; a record is drawn once
  const Reply q = c.get(run_path(id) + "/plots/response.png?quantities=z_m,x_m");
  EXPECT_EQ(q.status, 200) << q.body.substr(0, 300);
  EXPECT_TRUE(is_png(q.body));
  expect_problem(c.get(run_path(id) + "/plots/response.png?quantities=u_m_s,theta_deg"), 400,
                 "/query/quantities/1");
  expect_problem(c.get(run_path(id) + "/plots/response.png?cycles=3"), 400, "/query/cycles");
}

TEST_F(ApiFlight, GainSweepGivesClosedLoopEigenvaluesPerMember) {
  Client c = client();
  const json params = {{{"path", "/control/gains/K_theta_plus"}, {"values", {0.5, 1.0, 2.0}}}};
  // the preset gives K_theta in SI: a '+' value on top of it is one gain twice
  expect_problem(c.post("/v1/sweeps",
                        {{"base", {{"preset", "hawkmoth-pitch-control"}}}, {"parameters", params}}),
                 422, "/parameters/0/values/0");
  // null removes the preset's SI gain (merge patch)
  json base = linear_spec();
  base["control"]["gains"] = {{"K_theta_N_m_per_rad", nullptr}};
  const Reply r = c.post("/v1/sweeps", {{"base", base}, {"parameters", params}});
  ASSERT_EQ(r.status, 202) << r.body.substr(0, 600);
  const std::string sweep = "/v1/sweeps/" + std::to_string(r.doc()["id"].get<std::int64_t>());
  const auto t0 = Clock::now();
  json d;
  while (seconds_since(t0) < 120) {
    d = c.get(sweep).doc();
    if (d.value("done", false))
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(d["counts"].value("succeeded", 0), 3) << d.dump().substr(0, 600);
  const Reply t = c.get(sweep + "/table?fields=closed_loop_max_real_per_s,closed_loop_stable");
  ASSERT_EQ(t.status, 200) << t.body.substr(0, 400);
  const json rows = t.doc()["rows"];
  ASSERT_EQ(rows.size(), 3u);
  std::set<double> gains, reals;
  for (const auto &row : rows) {
    SCOPED_TRACE(row.dump());
    EXPECT_EQ(row["status"], "succeeded");
    ASSERT_TRUE(row["closed_loop_max_real_per_s"].is_number());
    gains.insert(row["/control/gains/K_theta_plus"].get<double>());
    reals.insert(row["closed_loop_max_real_per_s"].get<double>());
    // the member ran with the swept gain: its model has it
    const json res = c.get(run_path(row["run_id"]) + "/result").doc();
    EXPECT_NEAR(res["analysis"]["model"]["K_theta"]["plus"].get<double>(),
                row["/control/gains/K_theta_plus"].get<double>(), 1e-9);
  }
  EXPECT_EQ(gains, (std::set<double>{0.5, 1.0, 2.0}));
  EXPECT_EQ(reals.size(), 3u); // the gain moves the eigenvalues
  // the default table has every summary key of the members, the eigenvalues among them
  const json all = c.get(sweep + "/table").doc();
  EXPECT_NE(std::find(all["columns"].begin(), all["columns"].end(), "closed_loop_max_real_per_s"),
            all["columns"].end());
  // the sweep plot defaults to the closed loop's largest real part
  const Reply png = c.get(sweep + "/plot.png");
  EXPECT_EQ(png.status, 200) << png.body.substr(0, 300);
  EXPECT_TRUE(is_png(png.body));
}

TEST_F(ApiFlight, FlightSpecsThatDoNotFitAre422WithPointers) {
  Client c = client();
  json bad_control = stability_spec();
  bad_control["flight"]["trim"] = {{"controls", {{{"name", "wing_length"}}}}};
  json with_hinge = stability_spec();
  with_hinge["hinge"] = {{"model", "torsional_spring"}};
  json both = linear_spec();
  both["flight"] = {{"analysis", "trim"}};
  json bad_kind = linear_spec();
  bad_kind["control"]["analysis"] = "nonlinear";
  json bad_samples = stability_spec();
  bad_samples["flight"]["samples_per_cycle"] = 4;
  expect_refused(c, "/v1/runs",
                 {{"a trim control that is not one", bad_control, "/flight/trim/controls/0/name"},
                  {"flight with a hinge", with_hinge, "/flight"},
                  {"flight and control", both, "/flight"},
                  {"unknown control analysis", bad_kind, "/control/analysis"},
                  {"too few samples per cycle", bad_samples, "/flight/samples_per_cycle"}});
  // the same through validate, and nothing was queued for them
  expect_problem(c.post("/v1/validate", bad_control), 422, "/flight/trim/controls/0/name");
}

// A server of its own: the shared server's run list is expected to hold no failed run
// (ApiRuns.ListFiltersByStatusAndPreset).
TEST(ApiFlightTrim, TrimThatCannotExistFailsWithTheReason) {
  TempDir dir("wb-http-flight-trim");
  ServerProcess server(dir.path / "data", {"--workers", "1"});
  Client c(server.port());
  json spec = stability_spec();
  spec["flight"]["analysis"] = "trim";
  spec["flight"]["trim"] = {{"controls",
                             {{{"name", "stroke_amplitude"}, {"min_deg", 1}, {"max_deg", 2}},
                              {{"name", "stroke_plane"}},
                              {{"name", "stroke_offset"}}}}};
  const std::int64_t id = submit(c, spec);
  const json v = wait_terminal(c, id);
  EXPECT_EQ(v.value("status", ""), "failed") << v.dump().substr(0, 600);
  ASSERT_TRUE(v["error"].is_object()) << v.dump().substr(0, 600);
  EXPECT_NE(v["error"].value("message", "").find("no trim"), std::string::npos) << v["error"];
  EXPECT_FALSE(v["error"].value("code", "").empty());
  expect_problem(c.get(run_path(id) + "/result"), 409);
  expect_problem(c.get(run_path(id) + "/plots"), 409);
}

} // namespace
} // namespace wbtest::api::flight

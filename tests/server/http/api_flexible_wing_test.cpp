// HTTP tests of flexible-wing CFD runs (docs/API.md "Flexible wing CFD runs") against the real
// server: the coarse preset (8 cells per chord, no trim, derivatives and the rigid comparison;
// about 4 s of one core) submitted, followed to its end with progress, its result with the
// `analysis` member and the rigid wing's hover table, its plots as artifacts and on request;
// specs that do not fit and runs above the limits are 422 at the spec's member; and a sweep
// over f / f1 (two of seed 001 Table 1's values) whose table has the derivatives as columns.
#include "http_support.hpp"
#include "support/common.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace wbtest::api::flexible_wing {
namespace {

class ApiFlexibleWing : public SharedServerTest {};

json tiny() { return {{"preset", "fruitfly-flexible-cfd-coarse"}}; }

TEST_F(ApiFlexibleWing, TinyRunHasItsResultAndPlots) {
  Client c = client();
  const std::int64_t id = submit(c, tiny());
  ASSERT_GT(id, 0);
  const json view = wait_terminal(c, id);
  ASSERT_EQ(view.value("status", ""), "succeeded") << view.dump().substr(0, 600);
  EXPECT_EQ(view["progress"].value("fraction", 0.0), 1.0) << view["progress"].dump();
  const Reply res = c.get(run_path(id) + "/result");
  ASSERT_EQ(res.status, 200) << res.body.substr(0, 300);
  const json doc = res.doc();
  EXPECT_EQ(doc["analysis"]["kind"], "flexible_wing_cfd");
  const json &s = doc["summary"];
  for (const char *k : {"flexible_X_u_N_s_per_m", "flexible_M_u_N_s", "flexible_M_q_N_m_s_per_rad",
                        "flexible_max_real_part_per_s", "rigid_X_u_N_s_per_m",
                        "rigid_max_real_part_per_s", "frequency_ratio", "steps_per_cycle"}) {
    ASSERT_TRUE(s.contains(k) && s[k].is_number()) << k << ": " << s.dump().substr(0, 400);
    EXPECT_TRUE(std::isfinite(s[k].get<double>())) << k;
  }
  EXPECT_EQ(doc["analysis"]["wings"]["flexible"]["eigenvalues_per_s"].size(), 4u);
  EXPECT_EQ(doc["analysis"]["wings"]["rigid"]["eigenvalues_per_s"].size(), 4u);
  EXPECT_EQ(doc["tables"]["rigid_hover_cycle"]["rows"], s["steps_per_cycle"]);
  // the hover cycle's time series is in the result.json artifact and the CSV
  const json full = c.get(run_path(id) + "/artifacts/result.json").doc();
  EXPECT_EQ(full["time_series"]["rows"], s["steps_per_cycle"]);
  EXPECT_TRUE(full["time_series"]["columns"].contains("passive_pitch_deg"));
  const Reply csv = c.get(run_path(id) + "/artifacts/timeseries.csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.rfind("tau,t_s,", 0), 0u) << csv.body.substr(0, 100);

  // the plots: stored artifacts, and rendered on request at another size
  std::set<std::string> plots;
  for (const auto &p : c.get(run_path(id) + "/plots").doc().value("plots", json::array()))
    plots.insert(p.value("name", ""));
  EXPECT_EQ(plots, (std::set<std::string>{"eigenvalues", "passive_pitch", "deformed_chord"}));
  std::set<std::string> artifacts;
  for (const auto &a : c.get(run_path(id) + "/artifacts").doc().value("artifacts", json::array()))
    artifacts.insert(a.value("name", ""));
  for (const std::string name : {"eigenvalues", "passive_pitch", "deformed_chord"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(artifacts.count("plot_" + name + ".png"));
    const Reply p = c.get(run_path(id) + "/plots/" + name + ".png?width=500&height=350");
    EXPECT_EQ(p.status, 200) << p.body.substr(0, 300);
    EXPECT_TRUE(is_png(p.body));
  }
  // a plot of another run kind is not one of these
  EXPECT_NE(c.get(run_path(id) + "/plots/vorticity.png").status, 200);
}

TEST_F(ApiFlexibleWing, SpecsThatDoNotFitAre422AtTheirMember) {
  Client c = client();
  // a box too narrow for the stroke
  json narrow = tiny();
  narrow["flexible_wing"] = {{"grid", {{"domain_width_chords", 8}}}};
  expect_problem(c.post("/v1/runs", narrow), 422, "/flexible_wing/grid/domain_width_chords");
  // in an envelope: the pointer is into the envelope
  json coarse_grid = tiny();
  coarse_grid["flexible_wing"] = {{"grid", {{"cells_per_chord", 4}}}};
  expect_problem(c.post("/v1/runs", json{{"spec", coarse_grid}}), 422,
                 "/spec/flexible_wing/grid/cells_per_chord");
  // an unknown member, and the blade-element runs' members
  json unknown = tiny();
  unknown["flexible_wing"] = {{"coupling", {{"tolerance", 1e-4}}}};
  expect_problem(c.post("/v1/runs", unknown), 422, "/flexible_wing/coupling");
  json mixed = tiny();
  mixed["kinematics"] = {{"frequency_hz", 200}};
  expect_problem(c.post("/v1/runs", mixed), 422, "/kinematics");
  // a run above the server's work limit names the analysis and its cell steps
  json longer = tiny();
  longer["flexible_wing"] = {{"analysis", {{"startup_cycles", 1000}}},
                             {"grid", {{"cells_per_chord", 32}}}};
  const Reply r = c.post("/v1/runs", longer);
  expect_problem(r, 422, "/flexible_wing/analysis");
  EXPECT_NE(r.body.find("cell steps"), std::string::npos) << r.body.substr(0, 600);
}

// seed 001's derivative table over the wing's stiffness, at tiny size: the sweep's table has
// the derivatives and the largest real part as columns, one row per f / f1
TEST_F(ApiFlexibleWing, SweepOverTheFrequencyRatioTabulatesTheDerivatives) {
  Client c = client();
  const std::string path = "/flexible_wing/structure/frequency_ratio";
  const json body = {{"base", tiny()},
                     {"parameters", {{{"path", path}, {"values", {0.368, 0.461}}}}}};
  const Reply r = c.post("/v1/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body.substr(0, 600);
  const std::int64_t id = r.doc()["id"].get<std::int64_t>();
  const json done = wait_sweep_done(c, id);
  ASSERT_EQ(done["counts"].value("succeeded", 0), 2) << done.dump().substr(0, 600);
  const Reply t = c.get("/v1/sweeps/" + std::to_string(id) + "/table");
  ASSERT_EQ(t.status, 200) << t.body.substr(0, 400);
  const json table = t.doc();
  const std::vector<std::string> cols = table["columns"].get<std::vector<std::string>>();
  const std::vector<std::string> wanted = {path,
                                           "flexible_X_u_N_s_per_m",
                                           "flexible_X_w_N_s_per_m",
                                           "flexible_Z_w_N_s_per_m",
                                           "flexible_M_u_N_s",
                                           "flexible_M_q_N_m_s_per_rad",
                                           "flexible_X_u_over_m_per_s",
                                           "flexible_M_q_over_Iyy_per_s_rad",
                                           "flexible_max_real_part_per_s",
                                           "rigid_X_u_N_s_per_m",
                                           "rigid_M_q_N_m_s_per_rad",
                                           "rigid_max_real_part_per_s",
                                           "youngs_modulus_Pa"};
  for (const auto &w : wanted)
    EXPECT_NE(std::find(cols.begin(), cols.end(), w), cols.end()) << w;
  const json rows = table["rows"];
  ASSERT_EQ(rows.size(), 2u);
  for (const auto &row : rows) {
    SCOPED_TRACE(row.dump().substr(0, 300));
    // the member ran the swept stiffness: its f / f1 is the swept value
    EXPECT_NEAR(row["frequency_ratio"].get<double>(), row[path].get<double>(), 1e-9);
    for (const auto &w : wanted)
      EXPECT_TRUE(row[w].is_number() && std::isfinite(row[w].get<double>())) << w;
  }
  // a stiffer wing (lower f / f1) has a larger modulus and answers the perturbations otherwise
  EXPECT_GT(rows[0]["youngs_modulus_Pa"].get<double>(), rows[1]["youngs_modulus_Pa"].get<double>());
  EXPECT_NE(rows[0]["flexible_X_u_N_s_per_m"], rows[1]["flexible_X_u_N_s_per_m"]);
  // chosen fields as CSV, and the sweep plot (default y: the flexible wing's largest real part)
  const Reply csv =
      c.get("/v1/sweeps/" + std::to_string(id) +
            "/table?format=csv&fields=flexible_X_u_N_s_per_m,flexible_M_q_N_m_s_per_rad");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.rfind("index,run_id,status," + path + ",flexible_X_u_N_s_per_m,", 0), 0u)
      << csv.body.substr(0, 200);
  const Reply png = c.get("/v1/sweeps/" + std::to_string(id) + "/plot.png");
  EXPECT_EQ(png.status, 200) << png.body.substr(0, 300);
  EXPECT_TRUE(is_png(png.body));
}

} // namespace
} // namespace wbtest::api::flexible_wing

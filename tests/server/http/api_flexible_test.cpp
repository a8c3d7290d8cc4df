// HTTP tests of the flexible-wing runs (issue 5, docs/HINGE.md, docs/BENDING.md) against the
// real server: a sweep over the hawkmoth presets and the hinge stiffness (seed 000 Figs.
// 13-14 as a /table), the impulse disturbance with its plots, the spanwise bending analysis
// with its profile table and plots, and the errors of specs that combine what does not fit.
#include "http_support.hpp"
#include "support/common.hpp"

#include <map>
#include <thread>

namespace wbtest::api {
namespace {

class ApiFlexible : public SharedServerTest {};

using wbtest::is_png;

json hinge_base(const std::string &preset = "hawkmoth-forward-0.0") {
  return {{"preset", preset},
          {"hinge", {{"model", "torsional_spring"}}},
          {"aero", {{"center_of_pressure", "whitney_wood2010"}}},
          {"simulation", {{"steps_per_cycle", 100}, {"blades", 8}}}};
}

std::set<std::string> plot_names(Client &c, std::int64_t id) {
  std::set<std::string> out;
  for (const auto &p : c.get(run_path(id) + "/plots").doc().value("plots", json::array()))
    out.insert(p.value("name", ""));
  return out;
}

TEST_F(ApiFlexible, StiffnessSweepOverPresetsGivesTheFig13Table) {
  Client c = client();
  const json body = {
      {"base", hinge_base()},
      {"mode", "grid"},
      {"parameters",
       {{{"path", "/preset"}, {"values", {"hawkmoth-forward-0.9", "hawkmoth-forward-3.8"}}},
        {{"path", "/hinge/stiffness_factor"}, {"values", {1, 3}}}}}};
  const Reply r = c.post("/v1/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body.substr(0, 600);
  const std::int64_t id = r.doc()["id"].get<std::int64_t>();
  const json done = wait_sweep_done(c, id);
  ASSERT_EQ(done["counts"].value("succeeded", 0), 4) << done.dump().substr(0, 600);
  const Reply t = c.get("/v1/sweeps/" + std::to_string(id) +
                        "/table?fields=feathering_amplitude_deg,vertical_force_mean_N,"
                        "total_power_mean_W,efficiency_N_per_W,hinge_cycles_to_periodic");
  ASSERT_EQ(t.status, 200) << t.body.substr(0, 400);
  const json rows = t.doc()["rows"];
  ASSERT_EQ(rows.size(), 4u);
  std::map<std::string, std::map<double, double>> amp;
  for (const auto &row : rows) {
    SCOPED_TRACE(row.dump());
    ASSERT_TRUE(row["/preset"].is_string());
    EXPECT_GE(row["hinge_cycles_to_periodic"].get<double>(), 5);
    amp[row["/preset"].get<std::string>()][row["/hinge/stiffness_factor"].get<double>()] =
        row["feathering_amplitude_deg"].get<double>();
    // the member ran its own preset's kinematics
    const json run = c.get(run_path(row["run_id"]) + "/result").doc();
    EXPECT_EQ(run["spec"]["preset"], row["/preset"]);
  }
  for (const auto &[preset, by_k] : amp) // seed 000 Fig. 13a: amplitude falls as k rises
    EXPECT_GT(by_k.at(1), by_k.at(3)) << preset;
  // the table plots the sweep: amplitude over stiffness, one line per preset
  const Reply png = c.get("/v1/sweeps/" + std::to_string(id) +
                          "/plot.png?y=feathering_amplitude_deg&x=/hinge/stiffness_factor");
  EXPECT_EQ(png.status, 200) << png.body.substr(0, 300);
  EXPECT_TRUE(is_png(png.body));
}

TEST_F(ApiFlexible, DisturbanceRunHasItsRecoveryAndPlots) {
  Client c = client();
  json spec = hinge_base("hawkmoth-forward-2.1");
  spec["disturbance"] = {{"direction", "down"}, {"cycles", 6}};
  const std::int64_t id = submit(c, spec);
  const json v = wait_terminal(c, id);
  ASSERT_EQ(v.value("status", ""), "succeeded") << v.dump().substr(0, 400);
  // the time series is in the result.json artifact (/result is the lean document)
  const json res = c.get(run_path(id) + "/artifacts/result.json").doc();
  ASSERT_TRUE(res.contains("time_series")) << res.dump().substr(0, 400);
  EXPECT_EQ(res["time_series"]["rows"], 600);
  EXPECT_TRUE(res["time_series"]["columns"].contains("cz_e"));
  EXPECT_EQ(res["summary"]["disturbance_recovered"], 1);
  EXPECT_LT(res["summary"]["disturbance_recovery_wingbeats"].get<double>(), 2.0);
  const auto names = plot_names(c, id);
  for (const char *p : {"recovery", "feathering", "hinge", "disturbed_force", "forces"}) {
    EXPECT_TRUE(names.count(p)) << p;
    const Reply img = c.get(run_path(id) + "/plots/" + p + ".png");
    EXPECT_EQ(img.status, 200) << p << ": " << img.body.substr(0, 200);
    EXPECT_TRUE(is_png(img.body)) << p;
  }
  // a non-periodic record cannot be repeated
  expect_problem(c.get(run_path(id) + "/plots/recovery.png?cycles=2"), 400, "/query/cycles");
}

TEST_F(ApiFlexible, BendingRunHasSpanwiseProfilesAndPlots) {
  Client c = client();
  const std::int64_t id =
      submit(c, {{"preset", "blowfly-bending"}, {"simulation", {{"steps_per_cycle", 100}}}});
  const json v = wait_terminal(c, id);
  ASSERT_EQ(v.value("status", ""), "succeeded") << v.dump().substr(0, 400);
  const json res = c.get(run_path(id) + "/result").doc();
  const json &prof = res["tables"]["spanwise_profiles"];
  EXPECT_EQ(prof["rows"], 90); // 10 bins x 9 blades
  for (const char *col : {"bin", "r_m", "moment_N_m", "epe_J", "sed_J_m3"})
    EXPECT_TRUE(prof["columns"].contains(col)) << col;
  EXPECT_GT(res["summary"]["bending_max_tip_deflection_down_deg"].get<double>(), 10);
  const auto names = plot_names(c, id);
  for (const char *p :
       {"bending_moment", "tip_deflection", "elastic_energy", "spanwise_moment", "spanwise_epe"}) {
    EXPECT_TRUE(names.count(p)) << p;
    const Reply img = c.get(run_path(id) + "/plots/" + p + ".png?width=600&height=400");
    EXPECT_EQ(img.status, 200) << p << ": " << img.body.substr(0, 200);
    EXPECT_TRUE(is_png(img.body)) << p;
  }
}

TEST_F(ApiFlexible, SpecsThatDoNotCombineAre422WithPointers) {
  Client c = client();
  expect_refused(c, "/v1/runs",
                 {
                     {"disturbance without a hinge",
                      {{"preset", "hawkmoth-forward-2.1"}, {"disturbance", json::object()}},
                      "/disturbance"},
                     {"bending with a hinge",
                      [] {
                        json s = hinge_base();
                        s["bending"] = json::object();
                        return s;
                      }(),
                      "/bending"},
                     {"unknown coupling",
                      [] {
                        json s = hinge_base();
                        s["hinge"]["coupling"] = "glued";
                        return s;
                      }(),
                      "/hinge/coupling"},
                     {"bad stiffness table",
                      {{"preset", "blowfly-bending"},
                       {"bending",
                        {{"stiffness",
                          {{"type", "table"}, {"r_m", {0.001, 0.002}}, {"EI_N_m2", {1e-8, -1}}}}}}},
                      "/bending/stiffness/EI_N_m2/1"},
                 });
  // sweeping /preset under a base preset that overrides another would drop those overrides
  expect_problem(
      c.post("/v1/sweeps",
             {{"base", {{"preset", "hawkmoth-hinge"}}},
              {"parameters", {{{"path", "/preset"}, {"values", {"hawkmoth-forward-0.9"}}}}}}),
      422, "/base/preset");
}

} // namespace
} // namespace wbtest::api

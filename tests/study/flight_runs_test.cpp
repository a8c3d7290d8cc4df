// Flight and control run kinds through the spec (study/flight_spec.cpp, study/flight_run.cpp,
// study/control_run.cpp): the presets run and give schema-valid results with their analysis,
// an impossible trim fails the run with its reason, and bad specs name their JSON pointers.
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

namespace wb {
namespace {

RunConfig config(const Json &spec) { return load_config(spec, ""); }

// small averages keep these quick; the physics is checked in tests/flight and validation
Json quick(const std::string &preset) {
  return {{"preset", preset}, {"flight", {{"samples_per_cycle", 128}, {"step_study", {0.02}}}}};
}

void expect_valid_result(const RunConfig &cfg, const RunResult &res) {
  const Json doc = result_document(cfg, res);
  const auto problems = result_schema_problems(doc);
  for (const auto &p : problems)
    ADD_FAILURE() << p.pointer << ": " << p.message;
}

std::vector<std::string> pointers_of(const Json &spec) {
  try {
    config(spec);
  } catch (const SimError &e) {
    std::vector<std::string> out;
    for (const auto &p : e.problems())
      out.push_back(p.pointer + ": " + p.message);
    return out;
  }
  return {};
}

bool has_pointer(const std::vector<std::string> &ps, const std::string &ptr) {
  for (const auto &p : ps)
    if (p.rfind(ptr + ":", 0) == 0)
      return true;
  return false;
}

TEST(FlightRuns, StabilityRunHasTrimDerivativesMatricesAndModes) {
  const RunConfig cfg = config(quick("hawkmoth-hover-stability"));
  const RunResult res = run_spec(cfg);
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  const Json &a = res.analysis;
  EXPECT_EQ(a["kind"], "stability");
  EXPECT_TRUE(a["trim"]["trimmed"].get<bool>());
  const Json &lon = a["stability"]["longitudinal"];
  ASSERT_EQ(lon["A"].size(), 4u);
  EXPECT_EQ(lon["A"][3], Json({0.0, 0.0, 1.0, 0.0}));
  EXPECT_EQ(lon["B"]["matrix"].size(), 4u);
  EXPECT_EQ(lon["B"]["controls"].size(), 3u);
  EXPECT_EQ(lon["derivatives"].size(), 9u);
  EXPECT_EQ(lon["derivatives"]["M_q"]["unit"], "N m s/rad");
  EXPECT_FALSE(lon["modes"].empty());
  EXPECT_EQ(lon["pole_loci"].size(), 9u);
  EXPECT_TRUE(a["stability"].contains("lateral"));
  EXPECT_EQ(res.summary["longitudinal_unstable_modes"], 1);
  EXPECT_LT(res.summary["M_q_N_m_s_per_rad"].get<double>(), 0);
  EXPECT_EQ(res.tables.count("pole_loci"), 1u);
  expect_valid_result(cfg, res);
}

TEST(FlightRuns, TrimOnlyRunReportsTheControls) {
  Json spec = quick("fruitfly-hover-stability");
  spec["flight"]["analysis"] = "trim";
  const RunConfig cfg = config(spec);
  const RunResult res = run_spec(cfg);
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  EXPECT_LT(std::abs(res.summary["trim_residual_vertical"].get<double>()), 1e-6);
  EXPECT_NEAR(res.summary["vertical_force_mean_N"].get<double>(),
              res.summary["weight_N"].get<double>(), 1e-5 * res.summary["weight_N"].get<double>());
  EXPECT_FALSE(res.analysis.contains("stability"));
  expect_valid_result(cfg, res);
}

TEST(FlightRuns, NoTrimFailsTheRunWithTheReason) {
  Json spec = quick("hawkmoth-hover-stability");
  spec["flight"]["trim"] = {{"controls",
                             {{{"name", "stroke_amplitude"}, {"min_deg", 10}, {"max_deg", 12}},
                              {{"name", "stroke_plane"}},
                              {{"name", "stroke_offset"}}}}};
  const RunResult res = run_spec(config(spec));
  EXPECT_EQ(res.status, RunStatus::kFailed);
  EXPECT_NE(res.error.find("no trim within the allowed ranges"), std::string::npos) << res.error;
}

TEST(FlightRuns, FreeFlightRecordsEveryStepFromTheTrimmedRelease) {
  Json spec = quick("fruitfly-free-flight");
  spec["flight"]["free_flight"]["cycles"] = 3;
  spec["simulation"] = {{"steps_per_cycle", 40}};
  const RunConfig cfg = config(spec);
  const RunResult res = run_spec(cfg);
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  EXPECT_EQ(res.series.rows(), 3u * 40 + 1);
  // the perturbation sits on top of the release on the cycle (the same without it)
  Json still = spec;
  still["flight"]["free_flight"]["perturbation"] = {{"u_m_s", 0}};
  const RunResult base = run_spec(config(still));
  ASSERT_EQ(base.status, RunStatus::kSucceeded) << base.error;
  EXPECT_NEAR(res.series.column("u_m_s").front() - base.series.column("u_m_s").front(), 0.02,
              1e-12);
  EXPECT_NEAR(res.series.column("cycle").back(), 3, 1e-12);
  EXPECT_EQ(res.summary["free_flight_turned_over"], 0);
  expect_valid_result(cfg, res);
}

TEST(FlightRuns, SixDegreesOfFreedomFreeFlightHasTheLateralColumns) {
  Json spec = quick("fruitfly-free-flight");
  spec["flight"]["free_flight"] = {{"cycles", 2},
                                   {"degrees_of_freedom", "six"},
                                   {"perturbation", {{"v_m_s", 0.01}, {"p_deg_s", 5}}}};
  spec["simulation"] = {{"steps_per_cycle", 40}};
  const RunResult res = run_spec(config(spec));
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  EXPECT_NEAR(res.series.column("v_m_s").front(), 0.01, 0.005);
  EXPECT_GT(std::abs(res.series.column("roll_deg").back()), 0);
}

TEST(ControlRuns, LinearRunHasModesMapAndTheOpenLoop) {
  Json spec = {
      {"preset", "hawkmoth-pitch-control"},
      {"control",
       {{"map", {{"K_theta_plus", {{"points", 5}}}, {"K_thetadot_plus", {{"points", 4}}}}}}}};
  const RunConfig cfg = config(spec);
  const RunResult res = run_spec(cfg);
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  const Json &m = res.analysis["stability_map"];
  ASSERT_EQ(m["max_real_per_s"].size(), 5u);
  EXPECT_EQ(m["max_real_per_s"][0].size(), 4u);
  EXPECT_EQ(res.summary["closed_loop_stable"], 1);
  EXPECT_EQ(res.summary["open_loop_stable"], 0);
  EXPECT_EQ(res.analysis["closed_loop_modes"].size(), 3u);
  expect_valid_result(cfg, res);
}

TEST(ControlRuns, DelayedResponseAndDelayMap) {
  Json spec = {{"preset", "hawkmoth-delay-map"},
               {"control",
                {{"analysis", "delayed_response"},
                 {"delays", {{"tau_theta_cycles", 1}, {"tau_thetadot_cycles", 0.25}}},
                 {"simulation", {{"cycles", 10}}}}}};
  const RunResult r = run_spec(config(spec));
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  EXPECT_EQ(r.series.rows(), 10u * 30 + 1);
  EXPECT_NEAR(r.series.column("pitch_error_deg").front(), 20, 1e-9);
  Json map = {{"preset", "hawkmoth-delay-map"},
              {"control",
               {{"delay_map", {{"points_tau_theta", 4}, {"points_tau_thetadot", 3}}},
                {"simulation", {{"cycles", 10}}}}}};
  const RunConfig cfg = config(map);
  const RunResult m = run_spec(cfg);
  ASSERT_EQ(m.status, RunStatus::kSucceeded) << m.error;
  EXPECT_EQ(m.analysis["delay_map"]["rms_pitch_error_deg"].size(), 4u);
  EXPECT_EQ(m.summary["delay_map_cells"], 12);
  expect_valid_result(cfg, m);
}

TEST(ControlRuns, PassiveCoefficientsAreMeasuredOnTheAerodynamicModel) {
  Json spec = {{"preset", "hawkmoth-passive-coefficients"},
               {"control", {{"passive_sweeps", {{"samples_per_cycle", 128}}}}}};
  const RunResult res = run_spec(config(spec));
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  EXPECT_GT(res.summary["X_xdot_N_s_per_m"].get<double>(), 0);
  EXPECT_GT(res.summary["K_xdot_theta_N_s"].get<double>(), 0);
  EXPECT_EQ(res.tables.at("passive_advance_ratio").rows(), 7u);
}

TEST(ControlRuns, FitRunRecoversTheGainsOfASyntheticTrajectory) {
  // a trajectory from the mean moth itself (no noise): the fit returns its gains
  const PitchModel truth = mean_moth_seed003();
  std::vector<Real> t, x, th;
  for (int i = 0; i < 60; ++i)
    t.push_back(i * 0.004);
  ASSERT_TRUE(simulate_samples(truth, 0, 0, Eigen::Vector4d(0, 0, truth.theta_h_rad + 0.4, 0), t,
                               40, x, th));
  Json spec = {
      {"preset", "hawkmoth-pitch-control"},
      {"control",
       {{"analysis", "fit"}, {"trajectory", {{"t_s", t}, {"x_m", x}, {"theta_rad", th}}}}}};
  const RunConfig cfg = config(spec);
  const RunResult res = run_spec(cfg);
  ASSERT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  EXPECT_NEAR(res.summary["K_theta_fit"].get<double>(), truth.K_theta_N_m,
              1e-3 * truth.K_theta_N_m);
  EXPECT_NEAR(res.summary["K_xdot_fit"].get<double>(), truth.K_xdot(), 1e-3 * truth.K_xdot());
  EXPECT_EQ(res.series.rows(), 60u);
  expect_valid_result(cfg, res);
}

TEST(FlightSpecs, ProblemsNameTheirPointers) {
  const auto bad_control =
      pointers_of({{"preset", "hawkmoth-hover-stability"},
                   {"flight", {{"trim", {{"controls", {{{"name", "wing_length"}}}}}}}}});
  EXPECT_TRUE(has_pointer(bad_control, "/flight/trim/controls/0/name")) << bad_control.size();
  const auto with_hinge =
      pointers_of({{"preset", "hawkmoth-hinge"}, {"flight", {{"analysis", "trim"}}}});
  EXPECT_TRUE(has_pointer(with_hinge, "/flight"));
  const auto lateral =
      pointers_of({{"preset", "fruitfly-free-flight"},
                   {"flight", {{"free_flight", {{"perturbation", {{"v_m_s", 0.1}}}}}}}});
  EXPECT_TRUE(has_pointer(lateral, "/flight/free_flight/perturbation"));
  const auto body_angle_in_b = pointers_of(
      {{"preset", "hawkmoth-hover-stability"}, {"flight", {{"control_matrix", {"body_angle"}}}}});
  EXPECT_FALSE(body_angle_in_b.empty());
  const auto both = pointers_of(
      {{"preset", "hawkmoth-pitch-control"}, {"control", {{"gains", {{"K_theta_plus", 1}}}}}});
  EXPECT_TRUE(has_pointer(both, "/control/gains/K_theta_plus"));
  Json short_fit_spec = {{"preset", "hawkmoth-pitch-control"}};
  short_fit_spec["control"]["analysis"] = "fit";
  short_fit_spec["control"]["trajectory"] = {
      {"t_s", {0, 1, 2}}, {"x_m", {0, 1}}, {"theta_rad", {0, 1, 2}}};
  const auto short_fit = pointers_of(short_fit_spec);
  EXPECT_TRUE(has_pointer(short_fit, "/control/trajectory/x_m"));
  const auto csv_in_service =
      pointers_of({{"preset", "hawkmoth-pitch-control"},
                   {"control", {{"analysis", "fit"}, {"trajectory", {{"csv", "data.csv"}}}}}});
  EXPECT_TRUE(has_pointer(csv_in_service, "/control/trajectory/csv"));
}

} // namespace
} // namespace wb

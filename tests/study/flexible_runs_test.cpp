// The chordwise-flexible and bending runs through the spec (study/chordwise_run.hpp,
// study/bending_run.hpp): dispatch by run_spec, their summaries and series, the frequency
// ratio input, combinations that do not fit, and failures that say why.
#include "report/run_plots.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>

namespace {
using namespace wb;

RunResult run(const Json &spec, const std::vector<std::string> &sets = {}) {
  return run_spec(load_config(spec, "", sets));
}
double num(const RunResult &r, const char *key) { return r.summary.at(key).get<double>(); }

std::vector<Problem> problems_of(const Json &spec) {
  try {
    load_config(spec, "");
  } catch (const SimError &e) {
    return e.problems();
  }
  return {};
}

std::vector<std::string> plot_names(const RunConfig &cfg, const RunResult &r) {
  std::vector<std::string> out;
  for (const auto &p : report::run_plot_catalog(result_document(cfg, r)))
    out.push_back(p.name);
  return out;
}

const Json kChordwise = {{"preset", "fruitfly-chordwise"},
                         {"simulation", {{"steps_per_cycle", 200}, {"blades", 10}}}};

TEST(ChordwiseRun, PeriodicPassivePitchAndItsScales) {
  const RunConfig cfg = load_config(kChordwise, "");
  const RunResult r = run_spec(cfg);
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  EXPECT_GE(num(r, "chordwise_cycles_to_periodic"), 3);
  EXPECT_NEAR(num(r, "chordwise_frequency_ratio"), 0.165, 1e-9); // the modulus was solved for it
  EXPECT_GT(num(r, "chordwise_passive_pitch_amplitude_deg"), 1.0);
  EXPECT_GT(num(r, "chordwise_pi1"), 0);
  EXPECT_EQ(r.series.rows(), 200u);
  // the effective feathering is the rigid program plus the passive pitch (the aerodynamics
  // see the pitch predicted from the previous step: loose coupling, a lag of O(dt^3))
  const auto &eta = r.series.column("eta_deg"), &rigid = r.series.column("eta_rigid_deg"),
             &pp = r.series.column("passive_pitch_deg");
  for (std::size_t i = 0; i < eta.size(); i += 17)
    EXPECT_NEAR(eta[i], rigid[i] + pp[i], 0.01) << i;
  const auto names = plot_names(cfg, r);
  for (const char *p : {"passive_pitch", "feathering", "forces"})
    EXPECT_NE(std::find(names.begin(), names.end(), p), names.end()) << p;
}

TEST(ChordwiseRun, StifferChordPitchesLessAndTendsToTheRigidRun) {
  const RunResult soft = run(kChordwise);
  const RunResult stiff = run(kChordwise, {"/chordwise/frequency_ratio=0.02"});
  Json rigid_spec = kChordwise;
  rigid_spec["chordwise"] = nullptr; // merge patch: removes the chord, the rigid preset remains
  const RunResult rigid = run(rigid_spec);
  for (const RunResult *r : {&soft, &stiff, &rigid})
    ASSERT_EQ(r->status, RunStatus::kSucceeded) << r->error;
  EXPECT_LT(num(stiff, "chordwise_passive_pitch_amplitude_deg"),
            0.2 * num(soft, "chordwise_passive_pitch_amplitude_deg"));
  const double fz = num(rigid, "vertical_force_mean_N");
  EXPECT_LT(std::abs(num(stiff, "vertical_force_mean_N") - fz),
            std::abs(num(soft, "vertical_force_mean_N") - fz));
}

TEST(ChordwiseRun, TooSoftAChordFailsWithAReason) {
  const RunResult r = run(kChordwise, {"/chordwise/frequency_ratio=0.41"});
  EXPECT_EQ(r.status, RunStatus::kFailed);
  EXPECT_NE(r.error.find("linear beam"), std::string::npos) << r.error;
}

TEST(ChordwiseRun, CancelStops) {
  std::atomic<bool> stop{true};
  RunControl c;
  c.stop = &stop;
  EXPECT_EQ(run_spec(load_config(kChordwise, ""), c).status, RunStatus::kCancelled);
}

TEST(FlexibleSpecs, ProblemsCarryPointers) {
  Json s = kChordwise;
  s["chordwise"]["youngs_modulus_Pa"] = 1e9; // and the preset's frequency_ratio
  auto p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/chordwise/frequency_ratio");
  s = kChordwise;
  s["hinge"] = Json::object();
  p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/chordwise");
  s = {{"preset", "blowfly-bending"}, {"bending", {{"elastic_efficiency", 1.5}}}};
  p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/bending/elastic_efficiency");
  s = {{"preset", "blowfly-bending"},
       {"bending",
        {{"stiffness", {{"type", "logistic"}, {"root_EI_N_m2", 3e-8}, {"slope_per_mm", 1.7}}}}}};
  p = problems_of(s);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/bending/stiffness/midpoint_mm");
}

TEST(FlexibleSpecs, NameOrVectorErrorSaysBothForms) {
  // disturbance.direction is a oneOf of names and a 3-vector: one message at the pointer,
  // naming both forms (not valijson's complaint about the other branch too)
  for (const Json &bad : {Json("sideways"), Json::array({0, 0})}) {
    const auto p =
        problems_of({{"preset", "hawkmoth-hinge"}, {"disturbance", {{"direction", bad}}}});
    ASSERT_EQ(p.size(), 1u) << bad.dump();
    EXPECT_EQ(p[0].pointer, "/disturbance/direction");
    EXPECT_EQ(p[0].message, "must be one of down, up, forward, backward, or an array of 3 numbers");
  }
}

TEST(BendingRun, AddsBendingColumnsSummaryAndProfiles) {
  const RunConfig cfg = load_config({{"preset", "blowfly-bending"}}, "");
  const RunResult r = run_spec(cfg);
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  // the rigid run's own values are unchanged by the analysis that follows it
  const RunResult rigid = run({{"preset", "blowfly-lehmann"}});
  EXPECT_DOUBLE_EQ(num(r, "vertical_force_mean_N"), num(rigid, "vertical_force_mean_N"));
  // seed 002's headline figures are there (values: tests/validation/bending_cases.cpp)
  for (const char *k : {"bending_peak_normal_inertial_force_N",
                        "bending_root_moment_accel_down_N_m", "bending_max_tip_deflection_down_deg",
                        "bending_max_epe_down_J", "bending_deformation_power_W"})
    EXPECT_GT(std::abs(num(r, k)), 0) << k;
  EXPECT_EQ(r.series.rows(), rigid.series.rows());
  EXPECT_NO_THROW(r.series.column("bending_epe_J"));
  ASSERT_TRUE(r.tables.count("spanwise_profiles"));
  EXPECT_EQ(r.tables.at("spanwise_profiles").rows(), 10u * 9u); // bins x blades
  const Json doc = result_document(cfg, r);
  EXPECT_TRUE(result_schema_problems(doc).empty());
  const auto names = plot_names(cfg, r);
  for (const char *p : {"bending_moment", "tip_deflection", "elastic_energy", "spanwise_moment",
                        "spanwise_epe", "spanwise_load"})
    EXPECT_NE(std::find(names.begin(), names.end(), p), names.end()) << p;
  // every plot of the catalog renders into a figure without error
  for (const auto &n : names)
    EXPECT_NO_THROW(report::run_figure(doc, n, {})) << n;
}

} // namespace

// Flexible-wing CFD runs through the spec (/flexible_wing, study/flexible_wing_run.hpp): the
// presets, bad specs with the spec's pointers (FlexibleWingFlow's own ones mapped), the memory
// and work limits against the estimate, and one tiny analysis (the coarse preset: 8 cells per
// chord, 10 x 6 chords, one wingbeat from rest, one to settle, one averaged, no trim, the
// derivatives and the rigid comparison) whose result members are checked for what they must
// be: finite derivatives, A from them, four eigenvalues per wing, the rigid wing flying the
// flexible wing's passive pitch, inextensible chords, a valid result document. The tiny run
// takes about 4 s (one core), once for the file; stopping one takes a wingbeat.
#include "study/flexible_wing_run.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"
#include "study/study_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace wb::flexible_wing_cfd_runs_test {
namespace {

const Json kTiny = {{"preset", "fruitfly-flexible-cfd-coarse"}};

using study_support::has_at;
using study_support::problems;

// the problems of the tiny spec with one member set (the whole resolved spec, so that one
// member changes alone)
std::vector<Problem> with(const std::string &pointer, const Json &value) {
  Json s = resolve_spec(kTiny);
  s[Json::json_pointer(pointer)] = value;
  return problems(s);
}

struct Tiny {
  RunConfig cfg;
  RunResult result;
  Json doc;
  double wall_s = 0;
  std::vector<double> progress;
};

// the tiny analysis, run once for the whole file
const Tiny &tiny() {
  static const Tiny t = [] {
    Tiny r;
    r.cfg = load_config(kTiny, "");
    RunControl control;
    control.progress = [&r](double f, const std::string &) { r.progress.push_back(f); };
    const auto t0 = std::chrono::steady_clock::now();
    r.result = run_spec(r.cfg, control);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ tiny flexible-wing analysis: %.2f s ]\n", r.wall_s);
    r.doc = result_document(r.cfg, r.result);
    return r;
  }();
  return t;
}

double num(const Json &s, const std::string &key) {
  EXPECT_TRUE(s.contains(key) && s[key].is_number()) << key;
  return s.value(key, std::nan(""));
}

TEST(FlexibleWingCfdRuns, PresetsLoadWithoutAnInsectAndFitTheDefaultLimits) {
  for (const char *id : {"fruitfly-flexible-cfd", "fruitfly-flexible-cfd-coarse"}) {
    SCOPED_TRACE(id);
    const RunConfig cfg = load_config({{"preset", id}}, "");
    ASSERT_TRUE(cfg.flexible_wing.enabled);
    EXPECT_FALSE(cfg.cfd.enabled);
    EXPECT_TRUE(cfg.insect.wing.blades.empty());
    const FlexibleWingSetup &S = cfg.flexible_wing.setup;
    EXPECT_TRUE(S.flexible);
    EXPECT_DOUBLE_EQ(S.frequency_ratio, 0.414);
    EXPECT_EQ(S.youngs_modulus_Pa, 0); // f / f1 sets it
    EXPECT_DOUBLE_EQ(S.frequency_hz, 218);
    EXPECT_DOUBLE_EQ(S.Iyy_kg_m2, 5.1e-9);
    EXPECT_NEAR(cfg.flexible_wing.controls.amplitude_rad, 72 * kPi / 180, 1e-12);
    EXPECT_TRUE(cfg.flexible_wing.options.rigid_comparison);
    EXPECT_TRUE(cfg.flexible_wing.options.derivatives);
    EXPECT_TRUE(flexible_wing_limit_problems(cfg.flexible_wing, kDefaultMaxCfdMemoryBytes, kMaxWork)
                    .empty());
    // the service's work is the estimate's cell steps
    const FlexibleWingEstimate e = estimate_flexible_wing(cfg.flexible_wing);
    EXPECT_NEAR(estimate_work(cfg).pass, e.cell_steps / kCellStepsPerWork, 1e-6 * e.cell_steps);
  }
  const RunConfig full = load_config({{"preset", "fruitfly-flexible-cfd"}}, "");
  EXPECT_EQ(full.flexible_wing.setup.cells_per_chord, 16);
  EXPECT_TRUE(full.flexible_wing.options.trim);
  const FlexibleWingEstimate e = estimate_flexible_wing(full.flexible_wing);
  EXPECT_EQ(e.cells_x, 192);
  EXPECT_EQ(e.cells_y, 192);
  // the wingbeats are the analysis's own count, split into the two wings (the rigid one is not
  // re-trimmed: its start and derivative cases)
  EXPECT_EQ(e.flexible_cycles + e.rigid_cycles,
            static_cast<double>(cfd_hover_cycles(full.flexible_wing.options)));
  EXPECT_EQ(e.rigid_cycles, 8 + 6 * 1);         // seed 001's one-period derivative cases
  EXPECT_GT(e.flexible_cycles, e.rigid_cycles); // and the trim
  const RunConfig coarse = load_config(kTiny, "");
  EXPECT_EQ(coarse.flexible_wing.setup.cells_per_chord, 8);
  EXPECT_FALSE(coarse.flexible_wing.options.trim);
  EXPECT_EQ(estimate_flexible_wing(coarse.flexible_wing).flexible_cycles, 7);
}

// every default the schema states is the engine's (FlexibleWingSetup, FlapControls,
// CfdHoverOptions): a spec that gives all of them is the empty one
TEST(FlexibleWingCfdRuns, SchemaDefaultsAreTheEnginesDefaults) {
  const Json schema = Json::parse(run_spec_schema_text());
  const Json &groups = schema["properties"]["flexible_wing"]["properties"];
  Json given = Json::object();
  int defaults = 0;
  for (const auto &[group, g] : groups.items())
    if (g.contains("properties"))
      for (const auto &[name, p] : g["properties"].items())
        if (p.contains("default")) {
          given[group][name] = p["default"];
          ++defaults;
        }
  EXPECT_GE(defaults, 45);
  const FlexibleWingConfig a = load_config({{"flexible_wing", Json::object()}}, "").flexible_wing,
                           b = load_config({{"flexible_wing", given}}, "").flexible_wing;
  auto values = [](const FlexibleWingConfig &c) {
    const FlexibleWingSetup &S = c.setup;
    const CfdHoverOptions &o = c.options;
    return std::vector<double>{S.frequency_hz,
                               S.chord_m,
                               S.wing_length_m,
                               S.r2_m,
                               double(S.wings),
                               S.K,
                               S.hinge_forward_m,
                               S.hinge_above_m,
                               S.air_density_kg_m3,
                               S.air_viscosity_m2_s,
                               S.mass_kg,
                               S.Iyy_kg_m2,
                               S.gravity_m_s2,
                               double(S.flexible),
                               S.frequency_ratio,
                               S.youngs_modulus_Pa,
                               S.thickness_over_chord,
                               S.wing_density_kg_m3,
                               double(S.elements),
                               S.spectral_radius,
                               double(S.cells_per_chord),
                               S.domain_width_chords,
                               S.domain_height_chords,
                               S.hinge_height_fraction,
                               S.sponge_chords,
                               S.mask_thickness_cells,
                               S.cfl,
                               double(S.threads),
                               S.tolerance,
                               double(S.max_subiterations),
                               S.initial_relaxation,
                               c.controls.amplitude_rad,
                               c.controls.stroke_plane_rad,
                               c.controls.offset_rad,
                               double(o.startup_cycles),
                               double(o.settle_cycles),
                               double(o.average_cycles),
                               double(o.trim),
                               o.trim_tolerance,
                               double(o.max_trim_iterations),
                               o.jacobian_step_rad,
                               o.max_step_rad,
                               double(o.derivatives),
                               o.velocity_fraction,
                               o.rate_fraction,
                               double(o.derivative_settle_cycles),
                               double(o.derivative_average_cycles),
                               double(o.derivative_starts),
                               double(o.rigid_comparison),
                               double(o.trim_rigid),
                               double(o.free_flight_cycles),
                               double(o.chord_snapshots)};
  };
  const std::vector<double> va = values(a), vb = values(b);
  for (std::size_t i = 0; i < va.size(); ++i)
    EXPECT_NEAR(va[i], vb[i], 1e-12 * std::abs(va[i])) << "value " << i;
  // and the empty spec is the engine's own defaults
  EXPECT_EQ(a.options.startup_cycles, CfdHoverOptions{}.startup_cycles);
  EXPECT_EQ(a.setup.cells_per_chord, FlexibleWingSetup{}.cells_per_chord);
  EXPECT_EQ(a.controls.amplitude_rad, FlapControls{}.amplitude_rad);
}

TEST(FlexibleWingCfdRuns, BadSpecsNameTheSpecsPointers) {
  const std::string w = "/flexible_wing";
  // ranges (the schema and the reader)
  EXPECT_TRUE(has_at(with(w + "/grid/cells_per_chord", 4), w + "/grid/cells_per_chord"));
  EXPECT_TRUE(has_at(with(w + "/grid/cells_per_chord", 8.5), w + "/grid/cells_per_chord"));
  EXPECT_TRUE(has_at(with(w + "/controls/amplitude_deg", 0), w + "/controls/amplitude_deg"));
  EXPECT_TRUE(has_at(with(w + "/morphology/K", 1), w + "/morphology/K"));
  EXPECT_TRUE(
      has_at(with(w + "/coupling/max_subiterations", 0), w + "/coupling/max_subiterations"));
  EXPECT_TRUE(has_at(with(w + "/analysis/average_cycles", 0), w + "/analysis/average_cycles"));
  EXPECT_TRUE(has_at(with(w + "/morphology/r2_m", 0.01), w + "/morphology/r2_m"));
  for (const double eta : {0.0, -1e-4, 2.0})
    EXPECT_TRUE(has_at(with(w + "/grid/sponge_time_s", eta), w + "/grid/sponge_time_s")) << eta;
  EXPECT_TRUE(with(w + "/grid/sponge_time_s", 2e-4).empty());
  Json eta = resolve_spec(kTiny);
  eta[Json::json_pointer(w + "/grid/sponge_time_s")] = 2e-4;
  EXPECT_EQ(load_config(eta, "").flexible_wing.setup.sponge_time_s, 2e-4);
  EXPECT_EQ(load_config(kTiny, "").flexible_wing.setup.sponge_time_s, 0);
  // a domain too narrow for the stroke (2 r2 Z / c = 4.1 chords, two 1-chord sponges, 3)
  const auto narrow = with(w + "/grid/domain_width_chords", 8);
  ASSERT_TRUE(has_at(narrow, w + "/grid/domain_width_chords")) << SimError::format(narrow);
  EXPECT_NE(narrow[0].message.find("stroke"), std::string::npos) << narrow[0].message;
  EXPECT_TRUE(
      has_at(with(w + "/grid/domain_height_chords", 5.5), w + "/grid/domain_height_chords"));
  // a wider stroke needs a wider box: Z = 89 deg strokes 5.1 chords (10.1 with the rest)
  EXPECT_TRUE(has_at(with(w + "/controls/amplitude_deg", 89), w + "/grid/domain_width_chords"));
  // the stiffness twice
  EXPECT_TRUE(
      has_at(with(w + "/structure/youngs_modulus_Pa", 6e8), w + "/structure/frequency_ratio"));
  // a pitch schedule is a rigid wing's, and a rigid wing alone is not run
  EXPECT_TRUE(has_at(with(w + "/pitch_schedule_deg", {10, 20, 30}), w + "/pitch_schedule_deg"));
  EXPECT_TRUE(has_at(with(w + "/structure/flexible", false), w + "/structure/flexible"));
  // unknown members (the schema) and the other run kinds' members
  const auto unknown = with(w + "/grid/cels_per_chord", 8);
  EXPECT_TRUE(has_at(unknown, w + "/grid")) << SimError::format(unknown);
  EXPECT_TRUE(has_at(with(w + "/wing", 1), w)) << SimError::format(with(w + "/wing", 1));
  Json mixed = kTiny;
  mixed["simulation"] = {{"blades", 10}};
  EXPECT_TRUE(has_at(problems(mixed), "/simulation"));
  const auto bem = problems({{"preset", "blowfly-lehmann"}, {"flexible_wing", Json::object()}});
  EXPECT_TRUE(has_at(bem, "/insect")) << SimError::format(bem);
  const auto cfd =
      problems({{"preset", "cylinder-re100-coarse"}, {"flexible_wing", Json::object()}});
  EXPECT_TRUE(has_at(cfd, "/flexible_wing")) << SimError::format(cfd);
}

TEST(FlexibleWingCfdRuns, FlowPointersMapToTheSpecsGroups) {
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/cells_per_chord"),
            "/flexible_wing/grid/cells_per_chord");
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/Iyy_kg_m2"),
            "/flexible_wing/morphology/pitch_inertia_kg_m2");
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/tolerance"),
            "/flexible_wing/coupling/tolerance_chords");
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/frequency_ratio"),
            "/flexible_wing/structure/frequency_ratio");
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/sponge_time_s"),
            "/flexible_wing/grid/sponge_time_s");
  // the spec's own paths stay
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/controls/amplitude_deg"),
            "/flexible_wing/controls/amplitude_deg");
  EXPECT_EQ(flexible_wing_spec_pointer("/flexible_wing/pitch_schedule_deg/3"),
            "/flexible_wing/pitch_schedule_deg/3");
  EXPECT_EQ(flexible_wing_spec_pointer("/cfd/cfl"), "/cfd/cfl");
}

TEST(FlexibleWingCfdRuns, OverTheLimitsIsRefusedWithAReason) {
  const RunConfig cfg = load_config(kTiny, "");
  const auto mem = flexible_wing_limit_problems(cfg.flexible_wing, 1e5, 0);
  ASSERT_EQ(mem.size(), 1u);
  EXPECT_EQ(mem[0].pointer, "/flexible_wing/grid/cells_per_chord");
  EXPECT_NE(mem[0].message.find("MiB"), std::string::npos);
  const auto work = flexible_wing_limit_problems(cfg.flexible_wing, 0, 10);
  ASSERT_EQ(work.size(), 1u);
  EXPECT_EQ(work[0].pointer, "/flexible_wing/analysis");
  EXPECT_NE(work[0].message.find("cell steps"), std::string::npos);
  // the estimate: the grid and time step as FlexibleWingFlow makes them, the solver twice
  const FlexibleWingEstimate e = estimate_flexible_wing(cfg.flexible_wing);
  EXPECT_EQ(e.cells_x, 80);
  EXPECT_EQ(e.cells_y, 48);
  const double U = 2 * kPi * 218 * 1.31e-3 * 72 * kPi / 180, h = 0.8e-3 / 8;
  EXPECT_EQ(e.steps_per_cycle, static_cast<int>(std::ceil(2 * U / (0.6 * h * 218))));
  EXPECT_DOUBLE_EQ(e.bytes, 2 * e.solver_bytes);
  EXPECT_EQ(e.flexible_cycles, 7); // 1 from rest, 6 derivative cases of 1
  EXPECT_EQ(e.rigid_cycles, 7);
  EXPECT_NEAR(e.cell_steps, e.steps_per_cycle * (1.1 * 7 + 7) * 80.0 * 48.0, 1e-6 * e.cell_steps);
  // the rigid wing is re-trimmed only when the analysis trims
  Json untrimmed = kTiny;
  untrimmed["flexible_wing"] = {{"analysis", {{"trim_rigid", true}}}};
  EXPECT_EQ(estimate_flexible_wing(load_config(untrimmed, "").flexible_wing).rigid_cycles, 7);
  // a bigger analysis is more work
  Json spec = kTiny;
  spec["flexible_wing"] = {{"analysis", {{"trim", true}}}};
  EXPECT_GT(estimate_flexible_wing(load_config(spec, "").flexible_wing).cell_steps, e.cell_steps);
}

TEST(FlexibleWingCfdRuns, TinyAnalysisHasEveryResultMember) {
  const Tiny &t = tiny();
  ASSERT_EQ(t.result.status, RunStatus::kSucceeded) << t.result.error;
  // progress: at least once per wingbeat, monotone, ends at 1
  const FlexibleWingEstimate est = estimate_flexible_wing(t.cfg.flexible_wing);
  ASSERT_GE(static_cast<double>(t.progress.size()), est.flexible_cycles + est.rigid_cycles);
  EXPECT_TRUE(std::is_sorted(t.progress.begin(), t.progress.end()));
  EXPECT_EQ(t.progress.back(), 1.0);
  const Json &s = t.result.summary;
  const FlexibleWingEstimate e = estimate_flexible_wing(t.cfg.flexible_wing);
  EXPECT_EQ(num(s, "steps_per_cycle"), e.steps_per_cycle);
  EXPECT_EQ(num(s, "cells_x"), e.cells_x);
  EXPECT_EQ(num(s, "cells_y"), e.cells_y);
  EXPECT_NEAR(num(s, "frequency_ratio"), 0.414, 1e-9);
  EXPECT_GT(num(s, "youngs_modulus_Pa"), 0);
  EXPECT_NEAR(num(s, "reference_velocity_m_s"), 2 * kPi * 218 * 1.31e-3 * 72 * kPi / 180, 1e-9);
  // both wings: untrimmed controls, finite derivatives with their units, per unit mass
  for (const std::string w : {"flexible", "rigid"}) {
    SCOPED_TRACE(w);
    EXPECT_DOUBLE_EQ(num(s, w + "_amplitude_deg"), 72);
    for (int i = 0; i < 9; ++i) {
      const std::string name = kLongitudinalDerivativeNames[i];
      std::string unit = kLongitudinalDerivativeUnits[i];
      for (std::size_t k; (k = unit.find(' ')) != std::string::npos;)
        unit.replace(k, 1, "_");
      for (std::size_t k; (k = unit.find('/')) != std::string::npos;)
        unit.replace(k, 1, "_per_");
      const double d = num(s, w + "_" + name + "_" + unit);
      EXPECT_TRUE(std::isfinite(d)) << name;
      const Json &an = t.doc["analysis"]["wings"][w]["derivatives"][name];
      EXPECT_EQ(an["value"].get<double>(), d);
      EXPECT_EQ(an["unit"], kLongitudinalDerivativeUnits[i]);
      EXPECT_NEAR(an["per_mass"].get<double>(), d / (i < 6 ? 9.7e-7 : 5.1e-9),
                  1e-9 * std::abs(an["per_mass"].get<double>()));
    }
    // the derivatives are not all zero: the flow answers the perturbations
    EXPECT_GT(std::abs(num(s, w + "_X_u_N_s_per_m")), 1e-8);
    EXPECT_GT(std::abs(num(s, w + "_M_q_N_m_s_per_rad")), 1e-13);
    EXPECT_TRUE(std::isfinite(num(s, w + "_max_real_part_per_s")));
    EXPECT_GE(num(s, w + "_mean_subiterations"), 1.0 - 1e-9); // a mean of cycle means
  }
  // the rigid wing takes one flow step per time step, the flexible one at least as many
  EXPECT_NEAR(num(s, "rigid_mean_subiterations"), 1.0, 1e-9);
  EXPECT_EQ(num(s, "rigid_max_interface_residual_chords"), 0);
  EXPECT_LT(num(s, "flexible_max_interface_residual_chords"), 1e-3);

  // the analysis: A from the derivatives (seed 001 eq. 2.4), four eigenvalues, mode kinds
  const Json &an = t.doc["analysis"];
  EXPECT_EQ(an["kind"], "flexible_wing_cfd");
  for (const std::string w : {"flexible", "rigid"}) {
    SCOPED_TRACE(w);
    const Json &wa = an["wings"][w];
    EXPECT_EQ(wa["flexible"].get<bool>(), w == "flexible");
    ASSERT_EQ(wa["A"].size(), 4u);
    EXPECT_NEAR(wa["A"][0][0].get<double>(), num(s, w + "_X_u_over_m_per_s"), 1e-9);
    EXPECT_NEAR(wa["A"][2][2].get<double>(), num(s, w + "_M_q_over_Iyy_per_s_rad"), 1e-9);
    EXPECT_NEAR(std::abs(wa["A"][0][3].get<double>()), 9.81, 1e-12); // g
    EXPECT_EQ(wa["A"][3], Json::array({0.0, 0.0, 1.0, 0.0}));
    ASSERT_EQ(wa["eigenvalues_per_s"].size(), 4u);
    ASSERT_EQ(wa["eigenvalues_per_wingbeat"].size(), 4u);
    double max_re = -1e300, sum_re = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const double re = wa["eigenvalues_per_s"][k][0].get<double>();
      max_re = std::max(max_re, re);
      sum_re += re;
      EXPECT_NEAR(wa["eigenvalues_per_wingbeat"][k][0].get<double>(), re / 218, 1e-12);
    }
    // the trace of A is the sum of its eigenvalues
    double trace = 0;
    for (int i = 0; i < 4; ++i)
      trace += wa["A"][i][i].get<double>();
    EXPECT_NEAR(sum_re, trace, 1e-9 * (1 + std::abs(trace)));
    EXPECT_NEAR(wa["max_real_part_per_s"].get<double>(), max_re, 1e-9 * (1 + std::abs(max_re)));
    EXPECT_EQ(wa["stable"].get<bool>(), max_re < 0);
    ASSERT_FALSE(wa["modes"].empty());
    for (const auto &m : wa["modes"])
      EXPECT_TRUE(m["kind"].is_string() && !m["kind"].get<std::string>().empty());
    EXPECT_EQ(wa["trim_history"].size(), 1u); // no trim: the one evaluation
    EXPECT_FALSE(wa["trimmed"].is_null());
    EXPECT_EQ(wa["controls"]["amplitude_deg"].get<double>(), 72);
  }

  // the hover cycle: one row per time step; the rigid wing flies the flexible wing's passive
  // pitch (its schedule), which is a real motion of tens of degrees
  const TimeSeries &ts = t.result.series;
  ASSERT_EQ(ts.rows(), static_cast<std::size_t>(e.steps_per_cycle));
  for (const auto &col : ts.columns)
    for (double v : col)
      ASSERT_TRUE(std::isfinite(v));
  EXPECT_EQ(ts.column("tau").front(), 0);
  EXPECT_LT(ts.column("tau").back(), 1);
  ASSERT_TRUE(t.result.tables.count("rigid_hover_cycle"));
  const TimeSeries &rigid = t.result.tables.at("rigid_hover_cycle");
  const auto &fp = ts.column("passive_pitch_deg"), &rp = rigid.column("passive_pitch_deg");
  ASSERT_EQ(fp.size(), rp.size());
  const auto [lo, hi] = std::minmax_element(fp.begin(), fp.end());
  EXPECT_GT(*hi - *lo, 20) << "the flexible wing's passive pitch barely moves";
  for (std::size_t i = 0; i < fp.size(); ++i)
    ASSERT_NEAR(fp[i], rp[i], 1e-6) << "row " << i;
  // the flexible wing deflects; the loads of a flapping wing change sign over the cycle
  double te = 0;
  for (double v : ts.column("te_deflection_over_chord"))
    te = std::max(te, std::abs(v));
  EXPECT_GT(te, 0.05);
  EXPECT_NEAR(te, num(s, "flexible_max_te_deflection_over_chord"), 1e-12);
  const auto &X = ts.column("X_N");
  EXPECT_LT(*std::min_element(X.begin(), X.end()), 0);
  EXPECT_GT(*std::max_element(X.begin(), X.end()), 0);

  // chord snapshots (seed 001 Fig. 6): one per phase, leading edge to trailing edge, each as
  // long as the chord (the deflected chord is mapped inextensibly)
  const Json &ch = an["wings"]["flexible"]["chords"];
  ASSERT_EQ(ch["tau"].size(), 8u);
  for (const char *set : {"hover", "perturbed"}) {
    SCOPED_TRACE(set);
    ASSERT_EQ(ch[set].size(), 8u);
    for (const auto &c : ch[set]) {
      const auto x = c["x_m"].get<std::vector<double>>(), y = c["y_m"].get<std::vector<double>>();
      ASSERT_EQ(x.size(), 9u); // 8 elements
      ASSERT_EQ(y.size(), 9u);
      double len = 0;
      for (std::size_t i = 1; i < x.size(); ++i)
        len += std::hypot(x[i] - x[i - 1], y[i] - y[i - 1]);
      EXPECT_NEAR(len, 0.8e-3, 0.02 * 0.8e-3);
      // the leading edge is at the hinge, 0.3 mm above the centre of mass, on the stroke
      EXPECT_NEAR(y.front(), 0.3e-3, 1e-9);
      EXPECT_LE(std::abs(x.front()), 1.31e-3 * 72 * kPi / 180 + 1e-9);
    }
  }
  // the perturbed cycle differs from the hover
  EXPECT_NE(ch["hover"][2], ch["perturbed"][2]);

  // the document is valid by the result schema
  EXPECT_TRUE(result_schema_problems(t.doc).empty())
      << SimError::format(result_schema_problems(t.doc));
  EXPECT_EQ(t.doc["tables"]["rigid_hover_cycle"]["rows"], rigid.rows());
  EXPECT_NE(t.doc["time_series"]["note"].get<std::string>().find("hover cycle"), std::string::npos);
  EXPECT_NE(t.doc["metadata"]["model"].get<std::string>().find("seed 001"), std::string::npos);
}

// derivative_starts: the spec reaches the analysis, and every derivative carries its standard
// error and each start's value (the flexible wing alone, to stay quick)
TEST(FlexibleWingCfdRuns, DerivativeStartsReportTheirSpread) {
  const std::string a = "/flexible_wing/analysis";
  for (const double bad : {0.0, 17.0, 2.5})
    EXPECT_TRUE(has_at(with(a + "/derivative_starts", bad), a + "/derivative_starts")) << bad;
  Json spec = resolve_spec(kTiny);
  spec[Json::json_pointer(a + "/derivative_starts")] = 2;
  spec[Json::json_pointer(a + "/rigid_comparison")] = false;
  const RunConfig cfg = load_config(spec, "");
  EXPECT_EQ(cfg.flexible_wing.options.derivative_starts, 2);
  EXPECT_EQ(load_config(kTiny, "").flexible_wing.options.derivative_starts, 1);
  const RunResult r = run_spec(cfg, RunControl{});
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  const Json doc = result_document(cfg, r);
  const Json &an = doc["analysis"];
  EXPECT_EQ(an["perturbations"]["derivative_starts"], 2);
  for (int i = 0; i < 9; ++i) {
    const std::string name = kLongitudinalDerivativeNames[i];
    SCOPED_TRACE(name);
    const Json &d = an["wings"]["flexible"]["derivatives"][name];
    ASSERT_TRUE(d.contains("samples") && d["samples"].size() == 2u) << d.dump();
    const double x0 = d["samples"][0], x1 = d["samples"][1];
    EXPECT_NEAR(d["value"].get<double>(), (x0 + x1) / 2, 1e-12 * std::abs(x0 + x1) + 1e-300);
    EXPECT_NEAR(d["standard_error"].get<double>(), std::abs(x1 - x0) / 2,
                1e-9 * std::abs(x1 - x0) + 1e-300);
    const double scale = i < 6 ? 9.7e-7 : 5.1e-9;
    EXPECT_NEAR(d["per_mass_standard_error"].get<double>(),
                d["standard_error"].get<double>() / scale,
                1e-9 * d["per_mass_standard_error"].get<double>() + 1e-300);
  }
  EXPECT_NEAR(
      num(r.summary, "flexible_X_u_over_m_per_s_std_error"),
      an["wings"]["flexible"]["derivatives"]["X_u"]["per_mass_standard_error"].get<double>(),
      1e-12);
  // one start: no spread reported
  EXPECT_FALSE(
      tiny().doc["analysis"]["wings"]["flexible"]["derivatives"]["X_u"].contains("standard_error"));
}

TEST(FlexibleWingCfdRuns, StopCancelsTheRun) {
  const RunConfig cfg = load_config(kTiny, "");
  std::atomic<bool> stop{false};
  RunControl control;
  control.stop = &stop;
  int calls = 0;
  control.progress = [&](double, const std::string &) {
    if (++calls == 1)
      stop.store(true);
  };
  const RunResult r = run_spec(cfg, control);
  EXPECT_EQ(r.status, RunStatus::kCancelled);
  EXPECT_NE(r.error.find("cancelled"), std::string::npos) << r.error;
  // progress comes once per wingbeat and the stop flag is read every 64 steps, so the run ends
  // inside the wingbeat after the request: no second progress report (counted, not timed, so a
  // slow sanitizer build on a busy host cannot fail it)
  EXPECT_EQ(calls, 1);
}

} // namespace
} // namespace wb::flexible_wing_cfd_runs_test

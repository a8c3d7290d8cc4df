// Run specs: presets, overrides, and clear errors with JSON pointers for bad input.
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace wb {
namespace {

// every problem of a preset with --set assignments
std::vector<Problem> problems_of(Json spec, const std::filesystem::path &dir = ".",
                                 const std::vector<std::string> &sets = {});
std::vector<Problem> set_problems(const std::string &preset, const std::vector<std::string> &sets) {
  return problems_of({{"preset", preset}}, ".", sets);
}

// every problem of a bad spec, or empty when it loads
std::vector<Problem> problems_of(Json spec, const std::filesystem::path &dir,
                                 const std::vector<std::string> &sets) {
  try {
    load_config(spec, dir, sets);
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput);
    return e.problems();
  }
  return {};
}

bool has_problem_at(const std::vector<Problem> &ps, const std::string &pointer) {
  for (const auto &p : ps)
    if (p.pointer == pointer)
      return true;
  return false;
}

std::string dump(const std::vector<Problem> &ps) { return SimError::format(ps); }

TEST(Spec, SmallestSpecIsAPreset) {
  const RunConfig cfg = load_config(Json{{"preset", "blowfly-lehmann"}}, ".");
  EXPECT_EQ(cfg.insect.wing.blades.size(), 9u);
  EXPECT_DOUBLE_EQ(cfg.frequency_hz, 150);
  EXPECT_NEAR(cfg.insect.wing.mass_kg(), 239.04e-9, 1e-12);
}

TEST(Spec, EveryPresetLoadsRunsAndMatchesTheResultSchema) {
  ASSERT_GE(presets().size(), 12u);
  for (const auto &[id, doc] : presets()) {
    EXPECT_TRUE(doc.contains("sources")) << id << " has no citations";
    const Json resolved = resolve_spec({{"preset", id}});
    if (resolved.contains("cfd") || resolved.contains("flexible_wing"))
      continue; // CFD presets: tests/study/cfd_runs_test.cpp, flexible_wing_runs_test.cpp
    Json spec{{"preset", id}, {"simulation", {{"steps_per_cycle", 100}}}};
    const RunConfig cfg = load_config(spec, ".");
    const RunResult r = run_quasi_steady(cfg);
    ASSERT_EQ(r.status, RunStatus::kSucceeded) << id << ": " << r.error;
    const Json doc2 = result_document(cfg, r);
    const auto ps = result_schema_problems(doc2);
    EXPECT_TRUE(ps.empty()) << id << ": " << dump(ps);
    for (const char *k : {"vertical_force_mean_N", "horizontal_force_mean_N", "aero_power_mean_W",
                          "inertial_power_mean_W", "total_power_mean_W", "tip_velocity_mean_m_s",
                          "reynolds_number", "peak_horizontal_inertial_force_N"})
      EXPECT_TRUE(r.summary.contains(k)) << id << " " << k;
  }
}

TEST(Spec, OverridesReplacePresetValues) {
  const RunConfig cfg = load_config({{"preset", "blowfly-lehmann"}}, ".",
                                    {"/kinematics/frequency_hz=120", "/simulation/blades=30"});
  EXPECT_DOUBLE_EQ(cfg.frequency_hz, 120);
  EXPECT_EQ(cfg.insect.wing.blades.size(), 30u);
  EXPECT_NEAR(cfg.insect.wing.mass_kg(), 239.04e-9, 1e-12); // resampling keeps the mass
}

TEST(Spec, SetChangesOneElementOfAPresetArray) {
  const RunConfig cfg =
      load_config({{"preset", "blowfly-lehmann"}}, ".", {"/insect/wing/planform/chord_m/4=0.004"});
  EXPECT_DOUBLE_EQ(cfg.insect.wing.blades[4].chord_m, 0.004);
  EXPECT_NEAR(cfg.insect.wing.blades[3].chord_m, 3.38e-3 / 0.936, 1e-9);
}

TEST(Spec, UnknownKeysAreNamed) {
  const auto ps =
      problems_of({{"preset", "blowfly-lehmann"}, {"kinematics", {{"frequncy_hz", 150}}}});
  EXPECT_TRUE(has_problem_at(ps, "/kinematics")) << dump(ps);
  EXPECT_NE(dump(ps).find("frequncy_hz"), std::string::npos) << dump(ps);
}

TEST(Spec, UnknownPresetIsNamed) {
  const auto ps = problems_of({{"preset", "dragonfly"}});
  ASSERT_TRUE(has_problem_at(ps, "/preset")) << dump(ps);
  EXPECT_NE(dump(ps).find("blowfly-lehmann"), std::string::npos); // lists the known ones
}

TEST(Spec, NegativeMassFrequencyAndNaN) {
  EXPECT_TRUE(has_problem_at(set_problems("blowfly-lehmann", {"/insect/body/mass_kg=-1"}),
                             "/insect/body/mass_kg"));
  EXPECT_TRUE(has_problem_at(set_problems("blowfly-lehmann", {"/kinematics/frequency_hz=0"}),
                             "/kinematics/frequency_hz"));
  // "nan" is not a JSON number: it arrives as a string and the schema names it
  EXPECT_TRUE(has_problem_at(set_problems("blowfly-lehmann", {"/kinematics/frequency_hz=nan"}),
                             "/kinematics/frequency_hz"));
  const auto ps = set_problems("blowfly-lehmann", {"/insect/wing/planform/mass_kg/3=-1e-9"});
  EXPECT_TRUE(has_problem_at(ps, "/insect/wing/planform/mass_kg/3")) << dump(ps);
}

TEST(Spec, ChordLongerThanSpan) {
  EXPECT_TRUE(
      has_problem_at(set_problems("blowfly-lehmann", {"/insect/wing/planform/chord_m/4=0.02"}),
                     "/insect/wing/planform/chord_m/4"));
  EXPECT_TRUE(
      has_problem_at(set_problems("musca-engels", {"/insect/wing/planform/mean_chord_m=0.01"}),
                     "/insect/wing/planform/mean_chord_m"));
}

TEST(Spec, Limits) {
  EXPECT_TRUE(has_problem_at(set_problems("blowfly-lehmann", {"/simulation/blades=5000"}),
                             "/simulation/blades"));
  EXPECT_TRUE(
      has_problem_at(set_problems("blowfly-lehmann", {"/simulation/steps_per_cycle=1000000"}),
                     "/simulation/steps_per_cycle"));
  EXPECT_TRUE(has_problem_at(set_problems("blowfly-lehmann", {"/simulation/blades=2000",
                                                              "/simulation/steps_per_cycle=100000",
                                                              "/simulation/cycles=10"}),
                             "/simulation"));
}

TEST(Spec, ArrayLengthsMustAgree) {
  EXPECT_TRUE(
      has_problem_at(set_problems("blowfly-lehmann", {"/insect/wing/planform/mass_kg=[1e-9,1e-9]"}),
                     "/insect/wing/planform/mass_kg"));
}

TEST(Spec, SpecWithoutPresetMustBeComplete) {
  const auto ps = problems_of({{"kinematics", {{"frequency_hz", 100}}}});
  EXPECT_TRUE(has_problem_at(ps, "/insect/body/mass_kg")) << dump(ps);
  EXPECT_TRUE(has_problem_at(ps, "/kinematics/phi")) << dump(ps);
}

TEST(Spec, FlipOnlyForFeathering) {
  Json a{{"preset", "blowfly-lehmann"}};
  a["kinematics"]["phi"] = {{"type", "flip"},
                            {"aoa_downstroke_deg", 40},
                            {"aoa_upstroke_deg", 20},
                            {"rotation_cycle", 0.2}};
  EXPECT_TRUE(has_problem_at(problems_of(a), "/kinematics/phi/type"));
}

TEST(Spec, TabulatedProgramFromCsv) {
  const auto dir = std::filesystem::temp_directory_path() / "wb_spec_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "phi.csv");
    f << "phase,phi_deg\n";
    for (int i = 0; i < 50; ++i)
      f << i / 50.0 << "," << -60 * std::cos(2 * kPi * i / 50.0) << "\n";
  }
  Json a{{"preset", "blowfly-lehmann"}};
  a["kinematics"]["phi"] = {{"type", "tabulated"}, {"file", "phi.csv"}, {"column", "phi_deg"}};
  const RunConfig cfg = load_config(a, dir);
  const Jet j = cfg.angles.phi->eval(0.25 / cfg.frequency_hz);
  EXPECT_NEAR(j.v, 0.0, 1e-4);
  EXPECT_NEAR(j.d1, deg(60) * 2 * kPi * cfg.frequency_hz,
              1e-3 * deg(60) * 2 * kPi * cfg.frequency_hz);
  // unreadable file, missing column, bad row: all named at the program's pointer
  Json b = a;
  b["kinematics"]["phi"]["file"] = "missing.csv";
  EXPECT_TRUE(has_problem_at(problems_of(b, dir), "/kinematics/phi/file"));
  Json c = a;
  c["kinematics"]["phi"]["column"] = "psi_deg";
  EXPECT_TRUE(has_problem_at(problems_of(c, dir), "/kinematics/phi/column"));
  {
    std::ofstream f(dir / "bad.csv");
    f << "phase,phi_deg\n0,1\n0.5,abc\n0.7,3\n";
  }
  Json d = a;
  d["kinematics"]["phi"]["file"] = "bad.csv";
  const auto ps = problems_of(d, dir);
  ASSERT_TRUE(has_problem_at(ps, "/kinematics/phi/file"));
  EXPECT_NE(dump(ps).find("row 3"), std::string::npos) << dump(ps);
  std::filesystem::remove_all(dir);
}

TEST(Spec, ApplySetRejectsMalformedAssignments) {
  Json a{{"preset", "blowfly-lehmann"}};
  EXPECT_THROW(apply_set(a, "kinematics/frequency_hz=1"), SimError);
  EXPECT_THROW(apply_set(a, "/kinematics/frequency_hz"), SimError);
}

TEST(Spec, PresetChainsResolve) {
  const Json r = resolve_spec({{"preset", "hawkmoth-forward-5.0"}});
  EXPECT_DOUBLE_EQ(r["kinematics"]["frequency_hz"].get<double>(), 25.0);
  EXPECT_DOUBLE_EQ(r["insect"]["wing"]["length_m"].get<double>(), 0.05064); // from the base preset
}

TEST(Spec, RunIsCancellable) {
  const RunConfig cfg = load_config({{"preset", "blowfly-lehmann"}}, ".");
  std::atomic<bool> stop{true};
  RunControl ctl;
  ctl.stop = &stop;
  const RunResult r = run_quasi_steady(cfg, ctl);
  EXPECT_EQ(r.status, RunStatus::kCancelled);
}

TEST(Spec, ProgressIsReported) {
  const RunConfig cfg = load_config({{"preset", "blowfly-lehmann"}}, ".");
  double last = -1;
  int calls = 0;
  RunControl ctl;
  ctl.progress = [&](double f, const std::string &) {
    EXPECT_GE(f, last);
    last = f;
    ++calls;
  };
  run_quasi_steady(cfg, ctl);
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_GT(calls, 10);
}

} // namespace
} // namespace wb

namespace wb {
namespace {
struct NanProgram final : AngleProgram {
  Jet eval(Real t) const override { return {t > 1e-3 ? std::nan("") : 0.0, 0, 0}; }
};

TEST(Run, NonFiniteForcesFailTheRunWithAReason) {
  RunConfig cfg = load_config({{"preset", "blowfly-lehmann"}}, ".");
  cfg.angles.eta = std::make_shared<NanProgram>();
  const RunResult r = run_quasi_steady(cfg);
  EXPECT_EQ(r.status, RunStatus::kFailed);
  EXPECT_NE(r.error.find("non-finite"), std::string::npos) << r.error;
}
} // namespace
} // namespace wb

namespace wb {
namespace {
std::vector<Problem> problems_with(const std::string &preset,
                                   const std::vector<std::string> &sets) {
  try {
    load_config({{"preset", preset}}, ".", sets);
  } catch (const SimError &e) {
    return e.problems();
  }
  return {};
}

TEST(Spec, TransitionsMustBeResolvedInTime) {
  EXPECT_FALSE(problems_with("blowfly-lehmann", {"/kinematics/eta/rotation_cycle=1e-12"}).empty());
  EXPECT_FALSE(problems_with("blowfly-lehmann", {"/kinematics/phi/reversal_cycle=0.01"}).empty());
  EXPECT_TRUE(problems_with("blowfly-lehmann", {"/kinematics/phi/reversal_cycle=0.01",
                                                "/simulation/steps_per_cycle=1000"})
                  .empty());
}

TEST(Spec, OutOfRangeAndMalformedValuesAreProblemsNotCrashes) {
  EXPECT_THROW(
      load_config({{"preset", "blowfly-lehmann"}}, ".", {"/kinematics/frequency_hz=1e400"}),
      SimError);
  EXPECT_FALSE(problems_with("blowfly-lehmann", {"/insect/body/mass_kg=1e308"}).empty());
  EXPECT_FALSE(problems_with("blowfly-lehmann", {"/simulation/blades=1e308"}).empty());
  EXPECT_FALSE(problems_with("blowfly-lehmann", {"/simulation/blades=2.5"}).empty());
  EXPECT_FALSE(problems_with("fruitfly-flexible-hover", {"/kinematics/phi/K=0.99999"}).empty());
  EXPECT_THROW(load_config({{"preset", "blowfly-lehmann"}}, ".", {"/preset=musca-engels"}),
               SimError);
  EXPECT_THROW(
      load_config({{"preset", "blowfly-lehmann"}}, ".", {"/insect/wing/planform/r_m/99=1"}),
      SimError);
  EXPECT_THROW(read_json_file(std::filesystem::temp_directory_path()), SimError);
  const auto ps = problems_with(
      "blowfly-lehmann", {"/insect/wing/planform/r_m=[]", "/insect/wing/planform/width_m=[]",
                          "/insect/wing/planform/chord_m=[]", "/insect/wing/planform/mass_kg=[]",
                          "/insect/wing/planform/com_offset_m=[]"});
  EXPECT_FALSE(ps.empty());
}

TEST(Spec, CsvCellsWithTrailingCharactersAreRejected) {
  const auto dir = std::filesystem::temp_directory_path() / "wb_spec_csv_junk";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "phi.csv");
    f << "phase,phi_deg\n0,10\n0.3,60abc\n0.6,-20\n";
  }
  Json a{{"preset", "blowfly-lehmann"}};
  a["kinematics"]["phi"] = {{"type", "tabulated"}, {"file", "phi.csv"}, {"column", "phi_deg"}};
  EXPECT_THROW(load_config(a, dir), SimError);
  std::filesystem::remove_all(dir);
}

// an empty base directory (the service) refuses file references without opening anything
TEST(Spec, EmptyBaseDirRefusesFiles) {
  Json a{{"preset", "blowfly-lehmann"}};
  a["kinematics"]["phi"] = {{"type", "tabulated"}, {"file", "/etc/passwd"}, {"column", "phi_deg"}};
  try {
    load_config(a, "");
    FAIL() << "a file reference was accepted";
  } catch (const SimError &e) {
    ASSERT_FALSE(e.problems().empty());
    bool named = false;
    for (const auto &p : e.problems())
      named = named || (p.pointer == "/kinematics/phi/file" &&
                        p.message.find("does not read files") != std::string::npos);
    EXPECT_TRUE(named) << e.what();
    EXPECT_EQ(std::string(e.what()).find("root:"), std::string::npos);
  }
}
} // namespace
} // namespace wb

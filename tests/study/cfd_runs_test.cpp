// CFD runs through the spec (/cfd, study/cfd_run.hpp): the coarse cylinder preset for a few
// convective time units (finite coefficients, drag positive, field files, the result schema),
// progress and stop, moving bodies with prefixed keys, bad specs with their pointers, the
// memory and work limits, and a run that blows up ending failed with its last good time.
// Grids are tiny (8 cells per D): each test takes well under a second in a release build.
#include "cfd/field_io.hpp"
#include "study/cfd_run.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"
#include "study/study_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

namespace wb::cfd_runs_test {
namespace {

// the coarse cylinder preset, shortened
Json coarse(double duration_s = 4, Json outputs = Json::array({2.0, 4.0})) {
  return {{"preset", "cylinder-re100-coarse"},
          {"cfd", {{"duration_s", duration_s}, {"output_times_s", outputs}}}};
}

using study_support::has_at;
using study_support::problems;

double num(const Json &s, const char *key) { return s.at(key).get<double>(); }

TEST(CfdRuns, PresetsLoadWithoutAnInsect) {
  for (const char *id : {"cylinder-re100", "cylinder-re100-coarse"}) {
    const RunConfig cfg = load_config({{"preset", id}}, "");
    EXPECT_TRUE(cfg.cfd.enabled) << id;
    EXPECT_TRUE(cfg.insect.wing.blades.empty());
    EXPECT_NEAR(cfg.cfd.reynolds_number, 100, 1e-9);
    EXPECT_NEAR(cfg.cfd.flow.viscosity_m2_s, 0.01, 1e-12);
    ASSERT_EQ(cfg.cfd.bodies.size(), 1u);
    EXPECT_EQ(cfg.cfd.bodies[0].name, "cylinder");
  }
  const RunConfig full = load_config({{"preset", "cylinder-re100"}}, "");
  EXPECT_EQ(full.cfd.flow.cells[0], 832); // 52 D x 16 cells per D
  EXPECT_EQ(full.cfd.flow.cells[1], 512); // 32 D
  // the spec's sponge time reaches the solver's configuration (the coarse preset inherits it);
  // without one the solver's default applies
  EXPECT_NEAR(full.cfd.flow.sponge_time_s, 0.05, 1e-12);
  EXPECT_NEAR(load_config(coarse(), "").cfd.flow.sponge_time_s, 0.05, 1e-12);
  Json plain = resolve_spec(coarse());
  plain.erase("preset");
  plain["cfd"].erase("sponge_time_s");
  EXPECT_EQ(load_config(plain, "").cfd.flow.sponge_time_s, 0);
  // the pressure increment by default; the plain projection when asked for
  EXPECT_TRUE(full.cfd.flow.incremental_pressure);
  plain["cfd"]["incremental_pressure"] = false;
  EXPECT_FALSE(load_config(plain, "").cfd.flow.incremental_pressure);
  // the presets' vorticity sponge (the coarse one inherits it); without sponge_kind the
  // velocity sponge
  EXPECT_TRUE(full.cfd.flow.vorticity_sponge);
  EXPECT_TRUE(load_config(plain, "").cfd.flow.vorticity_sponge);
  plain["cfd"].erase("sponge_kind");
  EXPECT_FALSE(load_config(plain, "").cfd.flow.vorticity_sponge);
  plain["cfd"]["sponge_kind"] = "velocity";
  EXPECT_FALSE(load_config(plain, "").cfd.flow.vorticity_sponge);
  EXPECT_EQ(full.cfd.flow.threads, 2);
  // the full case is well inside the server's default limits; its work goes by cell steps
  EXPECT_TRUE(cfd_limit_problems(full.cfd, kDefaultMaxCfdMemoryBytes, kMaxWork).empty());
  const CfdEstimate e = estimate_cfd(full.cfd);
  EXPECT_NEAR(estimate_work(full).pass, e.cell_steps / kCellStepsPerWork, 1e-6 * e.cell_steps);
}

TEST(CfdRuns, CoarseCylinderGivesFiniteCoefficientsFieldsAndAValidResult) {
  const RunConfig cfg = load_config(coarse(), "");
  RunControl control;
  int calls = 0;
  double last = -1;
  bool monotone = true;
  control.progress = [&](double f, const std::string &) {
    ++calls;
    monotone = monotone && f >= last;
    last = f;
  };
  const RunResult r = run_spec(cfg, control);
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  EXPECT_GT(calls, 10);
  EXPECT_TRUE(monotone);
  EXPECT_EQ(last, 1.0);
  const Json &s = r.summary;
  // an impulsively started cylinder: drag positive and of order one, lift small (the
  // rotation pulse gives some)
  EXPECT_GT(num(s, "drag_coefficient_mean"), 0.5) << s.dump();
  EXPECT_LT(num(s, "drag_coefficient_mean"), 5);
  EXPECT_TRUE(std::isfinite(num(s, "lift_coefficient_rms")));
  EXPECT_LT(std::abs(num(s, "lift_coefficient_mean")), 1);
  EXPECT_TRUE(std::isfinite(num(s, "control_volume_drag_coefficient_mean")));
  EXPECT_GT(num(s, "steps"), 10);
  EXPECT_LT(num(s, "max_cfl"), 1); // target 0.5, measured after each step
  EXPECT_EQ(num(s, "cells"), 128.0 * 96.0);
  // the run ends at the first step end at or after 4 s (no step is shortened)
  EXPECT_GE(num(s, "simulated_time_s"), 4 - 1e-9);
  EXPECT_LT(num(s, "simulated_time_s"), 4.05);
  EXPECT_NEAR(num(s, "reynolds_number"), 100, 1e-9);
  // the estimate is close to the steps taken
  const CfdEstimate e = estimate_cfd(cfg.cfd);
  EXPECT_GT(e.steps, 0.5 * num(s, "steps"));
  EXPECT_LT(e.steps, 2.0 * num(s, "steps"));

  // time series: coefficients per row, finite
  const auto &cd = r.series.column("drag_coefficient");
  ASSERT_GT(r.series.rows(), 10u);
  for (const char *c :
       {"t_s", "lift_coefficient", "pressure_drag_coefficient", "moment_coefficient",
        "power_W_per_m", "cfl", "max_divergence_1_s", "control_volume_drag_coefficient"})
    for (double v : r.series.column(c))
      ASSERT_TRUE(std::isfinite(v)) << c;
  EXPECT_GT(cd.back(), 0);

  // field files at t = 2 and 4 s, in the field_io layout
  ASSERT_EQ(r.artifacts.size(), 2u);
  EXPECT_EQ(r.artifacts[0].name, "field_t0002.000.wbf");
  EXPECT_EQ(r.artifacts[1].name, "field_t0004.000.wbf");
  EXPECT_EQ(r.artifacts[1].media_type, "application/octet-stream");
  EXPECT_EQ(r.artifacts[1].bytes.substr(0, 8), "WBFIELD1");
  EXPECT_EQ(r.artifacts[1].bytes.size(), 96u + 4u * (16u + 4u * 128u * 96u));

  // the document: analysis kind cfd, the snapshot, the artifact list; valid by the schema
  const Json doc = result_document(cfg, r);
  EXPECT_TRUE(result_schema_problems(doc).empty()) << SimError::format(result_schema_problems(doc));
  EXPECT_EQ(doc["analysis"]["kind"], "cfd");
  const Json &snap = doc["analysis"]["vorticity_snapshot"];
  EXPECT_EQ(snap["nx"], 128);
  EXPECT_EQ(snap["ny"], 96);
  EXPECT_GE(snap["time_s"].get<double>(), 4 - 1e-9);
  EXPECT_LT(snap["time_s"].get<double>(), 4.05);
  EXPECT_EQ(snap["values_1_s"].size(), 128u * 96u);
  int inside = 0;
  for (const auto &m : snap["mask"])
    inside += m.get<int>();
  // a circle of diameter 8 cells: about 50 cells
  EXPECT_GT(inside, 25);
  EXPECT_LT(inside, 80);
  ASSERT_EQ(doc["artifacts"].size(), 2u);
  EXPECT_EQ(doc["artifacts"][0]["name"], "field_t0002.000.wbf");
  EXPECT_NE(doc["time_series"]["note"].get<std::string>().find("1/2 rho U^2 L"), std::string::npos);
}

TEST(CfdRuns, OutputsWriteTheFieldFilesNextToTheResult) {
  RunConfig cfg = load_config(coarse(1, Json::array({1.0})), "");
  const RunResult r = run_spec(cfg);
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  std::random_device rd;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("wb-cfd-out-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  write_outputs(cfg, r, dir);
  const auto file = dir / "field_t0001.000.wbf";
  ASSERT_TRUE(std::filesystem::exists(file));
  EXPECT_TRUE(std::filesystem::exists(dir / "result.json"));
  const cfd::FieldFile f = cfd::read_fields(file.string());
  EXPECT_EQ(f.n[0], 128);
  EXPECT_EQ(f.n[1], 96);
  EXPECT_GE(f.time_s, 1 - 1e-9); // the first step end at or after the requested 1 s
  EXPECT_LT(f.time_s, 1.05);
  ASSERT_EQ(f.names.size(), 4u);
  EXPECT_EQ(f.names[0], "vorticity 1/s");
  EXPECT_EQ(f.names[3], "mask -");
  // the mask is one at the cylinder's centre (0, 0): cell (32, 48) of the 4 D x 6 D origin
  EXPECT_GT(f.values[3][48 * 128 + 32], 0.99f);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

TEST(CfdRuns, StopCancelsTheRun) {
  const RunConfig cfg = load_config(coarse(50), "");
  std::atomic<bool> stop{false};
  RunControl control;
  control.stop = &stop;
  int calls = 0;
  control.progress = [&](double, const std::string &) {
    if (++calls == 3)
      stop.store(true);
  };
  const RunResult r = run_spec(cfg, control);
  EXPECT_EQ(r.status, RunStatus::kCancelled);
  EXPECT_NE(r.error.find("cancelled"), std::string::npos) << r.error;
}

TEST(CfdRuns, AbsurdCflEndsFailedWithTheLastGoodTime) {
  // CFL 8 without the viscous limit on the time step (Re 1e5): the explicit scheme blows up
  Json spec = coarse(20, Json::array());
  spec["cfd"]["cfl"] = 8;
  spec["cfd"]["reynolds_number"] = 1e5;
  const RunResult r = run_spec(load_config(spec, ""));
  ASSERT_EQ(r.status, RunStatus::kFailed) << r.summary.dump();
  EXPECT_NE(r.error.find("last good time"), std::string::npos) << r.error;
  EXPECT_TRUE(r.summary.contains("last_good_time_s"));
  EXPECT_LT(r.summary["last_good_time_s"].get<double>(), 20);
}

TEST(CfdRuns, MovingBodiesHaveTheirOwnKeysAndColumns) {
  // a pitching and heaving plate and a fixed ellipse in still fluid (no far field, no sponge)
  const Json spec = {{"cfd",
                      {{"viscosity_m2_s", 0.01},
                       {"reference_speed_m_s", 1},
                       {"far_field_m_s", {0, 0}},
                       {"sponge_width_m", 0},
                       {"domain", {{"x_m", {-3, 5}}, {"y_m", {-3, 3}}}},
                       {"cells_per_length", 8},
                       {"duration_s", 1},
                       {"sample_interval_s", 0},
                       {"bodies",
                        {{{"name", "plate"},
                          {"shape", {{"type", "plate"}, {"chord_m", 1}, {"thickness_m", 0.5}}},
                          {"motion",
                           {{"type", "oscillation"},
                            {"frequency_hz", 0.5},
                            {"heave_amplitude_m", 0.3},
                            {"pitch_amplitude_deg", 20}}}},
                         {{"name", "wing"},
                          {"shape", {{"type", "ellipse"}, {"chord_m", 1}, {"thickness_m", 0.5}}},
                          {"position_m", {2.5, 0}},
                          {"angle_deg", 30}}}}}}};
  const RunConfig cfg = load_config(spec, "");
  EXPECT_DOUBLE_EQ(cfg.cfd.reynolds_number, 100);
  const RunResult r = run_spec(cfg);
  ASSERT_EQ(r.status, RunStatus::kSucceeded) << r.error;
  for (const char *k : {"drag_coefficient_mean", "wing_drag_coefficient_mean",
                        "wing_lift_coefficient_rms", "power_mean_W_per_m"})
    EXPECT_TRUE(r.summary.contains(k) && std::isfinite(num(r.summary, k))) << k;
  // the moving plate works on the fluid; the fixed ellipse does not
  EXPECT_GT(num(r.summary, "power_mean_W_per_m"), 0);
  EXPECT_NEAR(num(r.summary, "wing_power_mean_W_per_m"), 0, 1e-12);
  EXPECT_NO_THROW(r.series.column("wing_lift_coefficient"));
  EXPECT_TRUE(r.artifacts.empty());
  // the snapshot is the end state when no output time is given
  const Json doc = result_document(cfg, r);
  EXPECT_GE(doc["analysis"]["vorticity_snapshot"]["time_s"].get<double>(), 1 - 1e-9);
  EXPECT_LT(doc["analysis"]["vorticity_snapshot"]["time_s"].get<double>(), 1.05);
  EXPECT_EQ(doc["analysis"]["bodies"].size(), 2u);
}

TEST(CfdRuns, MotionsHaveConsistentRates) {
  CfdBodyConfig b;
  b.motion.type = CfdMotion::Type::kOscillation;
  b.motion.frequency_hz = 2;
  b.motion.heave_amplitude_m = 0.4;
  b.motion.pitch_amplitude_rad = 0.3;
  b.motion.pitch_phase_rad = 1;
  const auto m = cfd_motion(b);
  const double t = 0.37, e = 1e-6;
  const cfd::Pose2 p = m(t), a = m(t - e), c = m(t + e);
  EXPECT_NEAR(p.velocity.y(), (c.centre.y() - a.centre.y()) / (2 * e), 1e-6);
  EXPECT_NEAR(p.rate_rad_s, (c.angle_rad - a.angle_rad) / (2 * e), 1e-6);
  b.motion = {};
  b.motion.type = CfdMotion::Type::kRotationPulse;
  b.motion.rate_rad_s = 1;
  b.motion.start_s = 1;
  b.motion.end_s = 3;
  const auto r = cfd_motion(b);
  EXPECT_EQ(r(0.5).rate_rad_s, 0);
  EXPECT_EQ(r(2).rate_rad_s, 1);
  EXPECT_NEAR(r(2).angle_rad, 1, 1e-12);
  EXPECT_NEAR(r(5).angle_rad, 2, 1e-12);
  EXPECT_EQ(r(5).rate_rad_s, 0);
}

TEST(CfdRuns, BadSpecsNameTheirPointers) {
  auto with = [](const std::string &pointer, const Json &value) {
    // the whole resolved spec, so that a body's member changes that member only
    Json s = resolve_spec(coarse());
    s[Json::json_pointer(pointer)] = value;
    return problems(s);
  };
  // a body outside the flow region (the sponge starts 1.5 D in from x = -4)
  EXPECT_TRUE(has_at(with("/cfd/bodies/0/position_m", {-3.5, 0}), "/cfd/bodies/0/position_m"));
  EXPECT_TRUE(has_at(with("/cfd/bodies/0/position_m", {0, 40}), "/cfd/bodies/0/position_m"));
  // a domain narrower than two sponge layers
  EXPECT_TRUE(has_at(with("/cfd/sponge_width_m", 7), "/cfd/sponge_width_m"));
  // a sponge time that is not positive, or one without a sponge
  EXPECT_TRUE(has_at(with("/cfd/sponge_time_s", 0), "/cfd/sponge_time_s"));
  EXPECT_TRUE(has_at(with("/cfd/sponge_time_s", -0.1), "/cfd/sponge_time_s"));
  EXPECT_TRUE(has_at(with("/cfd/incremental_pressure", 1), "/cfd/incremental_pressure"));
  EXPECT_TRUE(has_at(with("/cfd/sponge_kind", "pressure"), "/cfd/sponge_kind"));
  {
    Json s = resolve_spec(coarse());
    s["cfd"]["sponge_width_m"] = 0;
    s["cfd"]["far_field_m_s"] = {0, 0};
    s["cfd"]["sponge_time_s"] = 0.05;
    EXPECT_TRUE(has_at(problems(s), "/cfd/sponge_time_s"));
    EXPECT_TRUE(has_at(problems(s), "/cfd/sponge_kind")); // the coarse preset's vorticity
  }
  // non-positive sizes (the schema and the reader both name them)
  EXPECT_TRUE(has_at(with("/cfd/bodies/0/shape/diameter_m", -1), "/cfd/bodies/0/shape/diameter_m"));
  EXPECT_TRUE(has_at(with("/cfd/duration_s", 0), "/cfd/duration_s"));
  EXPECT_TRUE(has_at(with("/cfd/cells_per_length", 0), "/cfd/cells_per_length"));
  // an upside-down domain
  EXPECT_TRUE(has_at(with("/cfd/domain/x_m", {12, -4}), "/cfd/domain/x_m"));
  // too few cells across the body: 4 per diameter
  const auto few = with("/cfd/cells_per_length", 4);
  ASSERT_TRUE(has_at(few, "/cfd/bodies/0/shape/diameter_m")) << SimError::format(few);
  for (const auto &p : few) {
    if (p.pointer == "/cfd/bodies/0/shape/diameter_m") {
      EXPECT_NE(p.message.find("cells_per_length"), std::string::npos) << p.message;
    }
  }
  // Reynolds number and viscosity both given
  EXPECT_TRUE(has_at(with("/cfd/viscosity_m2_s", 0.01), "/cfd/viscosity_m2_s"));
  // output times outside the run
  EXPECT_TRUE(has_at(with("/cfd/output_times_s", {1, 9}), "/cfd/output_times_s/1"));
  // an unknown shape and motion
  EXPECT_TRUE(has_at(with("/cfd/bodies/0/shape/type", "square"), "/cfd/bodies/0/shape/type"));
  EXPECT_TRUE(
      has_at(with("/cfd/bodies/0/motion", {{"type", "wobble"}}), "/cfd/bodies/0/motion/type"));
  // a control volume in the sponge layer
  EXPECT_TRUE(has_at(with("/cfd/control_volume/x_m", {-4, 3}), "/cfd/control_volume/x_m"));
  // a /cfd run takes no insect
  Json mixed = coarse();
  mixed["simulation"] = {{"blades", 10}};
  EXPECT_TRUE(has_at(problems(mixed), "/simulation"));
  const auto two = problems({{"preset", "blowfly-lehmann"}, {"cfd", coarse()["cfd"]}});
  EXPECT_TRUE(has_at(two, "/insect")) << SimError::format(two);
}

TEST(CfdRuns, OverTheLimitsIsRefusedWithAReason) {
  const RunConfig cfg = load_config(coarse(), "");
  const auto mem = cfd_limit_problems(cfg.cfd, 1e5, 0);
  ASSERT_EQ(mem.size(), 1u);
  EXPECT_EQ(mem[0].pointer, "/cfd/cells_per_length");
  EXPECT_NE(mem[0].message.find("/cfd"), std::string::npos);
  EXPECT_NE(mem[0].message.find("MiB"), std::string::npos);
  const auto work = cfd_limit_problems(cfg.cfd, 0, 10);
  ASSERT_EQ(work.size(), 1u);
  EXPECT_EQ(work[0].pointer, "/cfd/duration_s");
  EXPECT_NE(work[0].message.find("cell steps"), std::string::npos);
  EXPECT_TRUE(cfd_limit_problems(cfg.cfd, kDefaultMaxCfdMemoryBytes, kMaxWork).empty());
}

} // namespace
} // namespace wb::cfd_runs_test

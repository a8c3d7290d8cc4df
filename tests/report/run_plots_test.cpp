// Result documents and sweep tables as figures (report/run_plots.hpp): a real quasi-steady run
// of the blowfly preset on a small grid, and hand-made sweep tables shaped as in docs/API.md.
#include "report/report_support.hpp"
#include "report/run_plots.hpp"

#include "render/png.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace wb::report {
namespace {

using test_support::ends_with;
using test_support::error_pointer;
using test_support::small_plot;

const std::string kMicro = "\xC2\xB5";

// the result document of one small run, computed once
const Json &blowfly() {
  static const Json doc = [] {
    const RunConfig cfg = load_config(
        {{"preset", "blowfly-lehmann"}, {"simulation", {{"blades", 5}, {"steps_per_cycle", 80}}}},
        ".");
    const RunResult r = run_quasi_steady(cfg);
    EXPECT_EQ(r.status, RunStatus::kSucceeded) << r.error;
    return result_document(cfg, r);
  }();
  return doc;
}

std::size_t rows() { return blowfly()["time_series"]["rows"].get<std::size_t>(); }

// a result document with only some time-series columns
Json with_columns(std::initializer_list<const char *> keep) {
  Json doc = blowfly();
  Json cols = Json::object();
  for (const char *c : keep)
    cols[c] = doc["time_series"]["columns"][c];
  doc["time_series"]["columns"] = cols;
  return doc;
}

double band_length(const render::Figure &f) {
  double s = 0;
  for (const auto &b : f.bands)
    s += b.x1 - b.x0;
  return s;
}

TEST(SplitUnit, SummaryKeys) {
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(split_unit("vertical_force_mean_N"), (P{"vertical force mean", "N"}));
  EXPECT_EQ(split_unit("aero_power_W_per_kg_body"), (P{"aero power", "W/kg body"}));
  EXPECT_EQ(split_unit("aero_power_W_per_kg_muscle"), (P{"aero power", "W/kg muscle"}));
  EXPECT_EQ(split_unit("tip_velocity_mean_m_s"), (P{"tip velocity mean", "m/s"}));
  EXPECT_EQ(split_unit("stroke_amplitude_deg"), (P{"stroke amplitude", "deg"}));
  EXPECT_EQ(split_unit("frequency_hz"), (P{"frequency", "Hz"}));
  EXPECT_EQ(split_unit("blades"), (P{"blades", ""}));
  EXPECT_EQ(split_unit("reynolds_number"), (P{"reynolds number", ""}));
  EXPECT_EQ(split_unit("r2_over_R"), (P{"r2 over R", ""}));
  EXPECT_EQ(split_unit("weight_N"), (P{"weight", "N"}));
  EXPECT_EQ(split_unit("total_power_mean_W"), (P{"total power mean", "W"}));
  EXPECT_EQ(split_unit("elastic_storage_J_per_cycle"), (P{"elastic storage", "J per cycle"}));
  EXPECT_EQ(split_unit("efficiency_N_per_W"), (P{"efficiency", "N/W"}));
  EXPECT_EQ(split_unit("pitch_moment_mean_N_m"), (P{"pitch moment mean", "N m"}));
  EXPECT_EQ(split_unit("wing_area_m2"), (P{"wing area", "m\xC2\xB2"}));
  EXPECT_EQ(split_unit("wing_mass_kg"), (P{"wing mass", "kg"}));
  EXPECT_EQ(split_unit("mean_chord_m"), (P{"mean chord", "m"}));
  EXPECT_EQ(split_unit("pitch_inertia_kg_m2"), (P{"pitch inertia", "kg m\xC2\xB2"}));
  EXPECT_EQ(split_unit("air_density_kg_m3"), (P{"air density", "kg/m\xC2\xB3"}));
  EXPECT_EQ(split_unit("air_viscosity_m2_s"), (P{"air viscosity", "m\xC2\xB2/s"}));
  EXPECT_EQ(split_unit("body_acceleration_m_s2"), (P{"body acceleration", "m/s\xC2\xB2"}));
  EXPECT_EQ(split_unit("pitch_rate_1_s"), (P{"pitch rate", "1/s"}));
  EXPECT_EQ(split_unit("t_s"), (P{"t", "s"}));
  EXPECT_EQ(split_unit("phi_rad"), (P{"phi", "rad"}));
  EXPECT_EQ(split_unit("pressure_Pa"), (P{"pressure", "Pa"}));
  EXPECT_EQ(split_unit("work_J"), (P{"work", "J"}));
}

TEST(SplitUnit, TimeSeriesColumnsAndEdgeCases) {
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(split_unit("aoa_r2_deg"), (P{"aoa r2", "deg"}));
  EXPECT_EQ(split_unit("right_tip_speed_m_s"), (P{"right tip speed", "m/s"}));
  EXPECT_EQ(split_unit("peak_vertical_inertial_force_A4_N"),
            (P{"peak vertical inertial force A4", "N"}));
  EXPECT_EQ(split_unit(""), (P{"", ""}));
  EXPECT_EQ(split_unit("_N"), (P{" N", ""})); // a bare suffix is a name, not a unit
  EXPECT_EQ(split_unit("Nm"), (P{"Nm", ""}));
}

// Regression (found by this suite): the summary key
// elastic_storage_W_per_kg (study/run.cpp, docs/MODEL.md) has no suffix of its own, so it
// splits at "_kg" into ("elastic storage W per", "kg").
TEST(SplitUnit, WattsPerKilogramWithoutQualifier) {
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(split_unit("elastic_storage_W_per_kg"), (P{"elastic storage", "W/kg"}));
}

TEST(RunPlotCatalog, ListsTheFourPlotsOfAQuasiSteadyRun) {
  const auto cat = run_plot_catalog(blowfly());
  std::vector<std::string> names;
  for (const auto &p : cat)
    names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"kinematics", "forces", "power", "stroke"}));
  for (const auto &p : cat) {
    EXPECT_FALSE(p.title.empty()) << p.name;
    EXPECT_FALSE(p.quantities.empty()) << p.name;
  }
  EXPECT_EQ(cat[0].quantities,
            (std::vector<std::string>{"phi_deg", "theta_deg", "eta_deg", "aoa_r2_deg"}));
  EXPECT_EQ(cat[2].quantities,
            (std::vector<std::string>{"aero_power_W", "inertial_power_W", "total_power_W"}));
}

TEST(RunPlotCatalog, WithoutTimeSeriesIsEmpty) {
  Json doc = blowfly();
  doc.erase("time_series");
  EXPECT_TRUE(run_plot_catalog(doc).empty());
  EXPECT_TRUE(time_series_columns(doc).empty());
  EXPECT_TRUE(run_plot_catalog(Json::object()).empty());
  Json no_time = blowfly();
  no_time["time_series"]["columns"].erase("t_s");
  EXPECT_TRUE(run_plot_catalog(no_time).empty());
  Json broken = blowfly();
  broken["time_series"] = "not an object";
  EXPECT_TRUE(run_plot_catalog(broken).empty());
}

TEST(RunPlotCatalog, OnlyThePlotsWhoseColumnsArePresent) {
  const auto cat = run_plot_catalog(with_columns({"t_s", "force_z_N", "phi_deg"}));
  ASSERT_EQ(cat.size(), 2u);
  EXPECT_EQ(cat[0].name, "kinematics");
  EXPECT_EQ(cat[0].quantities, (std::vector<std::string>{"phi_deg"}));
  EXPECT_EQ(cat[1].name, "forces");
  EXPECT_EQ(cat[1].quantities, (std::vector<std::string>{"force_z_N"}));
}

TEST(TimeSeriesColumns, NamesWithUnits) {
  const auto cols = time_series_columns(blowfly());
  EXPECT_GT(cols.size(), 20u);
  auto unit_of = [&](const std::string &name) {
    for (const auto &[n, u] : cols)
      if (n == name)
        return u;
    return std::string("(missing)");
  };
  EXPECT_EQ(unit_of("t_s"), "s");
  EXPECT_EQ(unit_of("phi_deg"), "deg");
  EXPECT_EQ(unit_of("force_z_N"), "N");
  EXPECT_EQ(unit_of("total_power_W"), "W");
}

TEST(RunFigure, KinematicsInDegrees) {
  const render::Figure f = run_figure(blowfly(), "kinematics", small_plot());
  EXPECT_EQ(f.title, "Wing kinematics");
  EXPECT_TRUE(ends_with(f.y.label, "(deg)")) << f.y.label;
  EXPECT_EQ(f.x.label, "time (t/T)");
  ASSERT_EQ(f.lines.size(), 4u);
  EXPECT_EQ(f.lines[0].label, "stroke angle \xCF\x86");
  EXPECT_EQ(f.lines[3].label, "angle of attack at r\xE2\x82\x82");
  for (const auto &ln : f.lines)
    EXPECT_EQ(ln.x.size(), rows() + 1) << ln.label;
  // the stroke angle of the preset: 135 deg peak to peak
  const auto [lo, hi] = std::minmax_element(f.lines[0].y.begin(), f.lines[0].y.end());
  EXPECT_NEAR(*hi - *lo, 135, 3);
  EXPECT_EQ(f.width_px, 400);
  EXPECT_EQ(f.height_px, 260);
}

TEST(RunFigure, ForcesInMillinewtonsOrMicronewtons) {
  const render::Figure f = run_figure(blowfly(), "forces", small_plot());
  EXPECT_EQ(f.title, "Aerodynamic forces");
  EXPECT_TRUE(ends_with(f.y.label, "(mN)") || ends_with(f.y.label, "(" + kMicro + "N)"))
      << f.y.label;
  ASSERT_EQ(f.lines.size(), 4u);
  EXPECT_EQ(f.lines[0].label, "vertical, both wings");
  EXPECT_TRUE(f.lines[2].dashed); // right wing
  EXPECT_FALSE(f.lines[1].dashed);
  // the plotted values are the column scaled to the unit: mean vertical force 596 uN (paper)
  const double factor = ends_with(f.y.label, "(mN)") ? 1e3 : 1e6;
  const auto &col = blowfly()["time_series"]["columns"]["force_z_N"]["values"];
  ASSERT_EQ(col.size(), rows());
  double mean = 0;
  for (std::size_t i = 0; i < rows(); ++i) {
    EXPECT_NEAR(f.lines[0].y[i], factor * col[i].get<double>(), 1e-9);
    mean += col[i].get<double>() / double(rows());
  }
  EXPECT_GT(mean, 2e-4);
  EXPECT_LT(mean, 2e-3);
}

TEST(RunFigure, PowerShadesNegativeTotalPower) {
  const render::Figure f = run_figure(blowfly(), "power", small_plot());
  EXPECT_EQ(f.title, "Power");
  ASSERT_EQ(f.lines.size(), 3u);
  EXPECT_NE(f.y.label.find("W)"), std::string::npos) << f.y.label;
  EXPECT_FALSE(f.lines[0].shade_negative);
  EXPECT_TRUE(f.lines[2].shade_negative);
  EXPECT_FALSE(f.lines[2].negative_label.empty());
}

TEST(RunFigure, DownstrokeIsAboutHalfOfEveryCycle) {
  for (const char *name : {"kinematics", "forces", "power"}) {
    const render::Figure f = run_figure(blowfly(), name, small_plot());
    ASSERT_FALSE(f.bands.empty()) << name;
    EXPECT_EQ(f.band_label, "downstroke");
    EXPECT_NEAR(band_length(f), 0.5, 0.05) << name;
    for (const auto &b : f.bands) {
      EXPECT_GE(b.x0, 0);
      EXPECT_LE(b.x1, 1);
      EXPECT_LT(b.x0, b.x1);
    }
  }
  // the stroke angle rises inside the bands
  const render::Figure k = run_figure(blowfly(), "kinematics", small_plot());
  const auto &phi = k.lines[0];
  for (std::size_t i = 0; i + 1 < rows(); ++i) {
    const double mid = 0.5 * (phi.x[i] + phi.x[i + 1]);
    bool inside = false;
    for (const auto &b : k.bands)
      inside = inside || (mid > b.x0 && mid < b.x1);
    EXPECT_EQ(inside, phi.y[i + 1] > phi.y[i]) << "t/T = " << mid;
  }
}

TEST(RunFigure, CyclesRepeatTheStoredCycle) {
  PlotOptions o = small_plot();
  o.cycles = 3;
  const render::Figure f = run_figure(blowfly(), "forces", o);
  ASSERT_TRUE(f.x.min && f.x.max);
  EXPECT_EQ(*f.x.min, 0);
  EXPECT_EQ(*f.x.max, 3);
  for (const auto &ln : f.lines) {
    EXPECT_EQ(ln.x.size(), 3 * rows() + 1);
    EXPECT_DOUBLE_EQ(ln.x.back(), 3);
  }
  const render::Figure one = run_figure(blowfly(), "forces", small_plot());
  EXPECT_NEAR(band_length(f), 3 * band_length(one), 1e-9);
  EXPECT_EQ(f.bands.size(), 3 * one.bands.size());
}

TEST(RunFigure, QuantitiesOverrideTheDefaults) {
  PlotOptions o = small_plot();
  o.quantities = {"force_x_N", "right_force_x_N"};
  const render::Figure f = run_figure(blowfly(), "forces", o);
  ASSERT_EQ(f.lines.size(), 2u);
  EXPECT_EQ(f.lines[0].label, "horizontal, both wings");
  EXPECT_EQ(f.lines[1].label, "right force x"); // from the column name
  EXPECT_TRUE(f.lines[1].dashed);
  EXPECT_EQ(f.y.label.rfind("value (", 0), 0u) << f.y.label;

  o.quantities = {"phi_deg"};
  const render::Figure one = run_figure(blowfly(), "kinematics", o);
  EXPECT_EQ(one.title, "Time series");
  EXPECT_EQ(one.y.label, "phi (deg)");
  ASSERT_EQ(one.lines.size(), 1u);

  o.quantities = {"right_tip_speed_m_s"};
  EXPECT_EQ(run_figure(blowfly(), "kinematics", o).y.label, "right tip speed (m/s)");
}

TEST(RunFigure, MixedUnitsAreRejectedAtTheSecondQuantity) {
  PlotOptions o = small_plot();
  o.quantities = {"force_z_N", "phi_deg"};
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "forces", o); }), "/quantities/1");
  o.quantities = {"force_z_N", "force_x_N", "aero_power_W"};
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "power", o); }), "/quantities/2");
}

TEST(RunFigure, UnknownQuantityAndName) {
  PlotOptions o = small_plot();
  o.quantities = {"force_q_N"};
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "forces", o); }), "/quantities/0");
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "vorticity", small_plot()); }), "/name");
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "", small_plot()); }), "/name");
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "Forces", small_plot()); }), "/name");
}

TEST(RunFigure, MissingPartsOfTheDocumentAreNamed) {
  Json no_series = blowfly();
  no_series.erase("time_series");
  EXPECT_EQ(error_pointer([&] { run_figure(no_series, "forces", small_plot()); }), "/time_series");
  EXPECT_EQ(error_pointer([&] { run_figure(with_columns({"force_z_N"}), "forces", small_plot()); }),
            "/time_series/columns/t_s");
  Json no_f = blowfly();
  no_f["spec"]["kinematics"].erase("frequency_hz");
  EXPECT_EQ(error_pointer([&] { run_figure(no_f, "kinematics", small_plot()); }),
            "/spec/kinematics/frequency_hz");
  EXPECT_EQ(error_pointer([&] {
              run_figure(with_columns({"t_s", "phi_deg", "eta_deg"}), "stroke", small_plot());
            }),
            "/time_series/columns/theta_deg");
  Json no_length = blowfly();
  no_length["spec"]["insect"]["wing"].erase("length_m");
  EXPECT_EQ(error_pointer([&] { run_figure(no_length, "stroke", small_plot()); }),
            "/spec/insect/wing/length_m");
}

TEST(RunFigure, OptionsAreCheckedFirst) {
  PlotOptions o = small_plot();
  o.cycles = 0;
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "forces", o); }), "/cycles");
  o = small_plot();
  o.width_px = 100;
  EXPECT_EQ(error_pointer([&] { run_figure(blowfly(), "nonsense", o); }), "/width");
}

TEST(RunFigure, StrokeDiagramInMillimetres) {
  const render::Figure f = run_figure(blowfly(), "stroke", small_plot());
  EXPECT_TRUE(f.equal_aspect);
  EXPECT_TRUE(ends_with(f.x.label, "(mm)")) << f.x.label;
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_EQ(f.lines[0].x.size(), rows() + 1); // closed tip path
  // tip path: arc length of the 8.42 mm wing over the 135 deg stroke
  const auto [lo, hi] = std::minmax_element(f.lines[0].x.begin(), f.lines[0].x.end());
  EXPECT_NEAR(*hi - *lo, 8.42 * 135 * M_PI / 180, 0.5);
  ASSERT_EQ(f.segments.size(), 2u);
  EXPECT_EQ(f.segments[0].x0.size() + f.segments[1].x0.size(), 24u);
  EXPECT_GT(f.segments[0].x0.size(), 8u); // about half the chords in each half stroke
  EXPECT_GT(f.segments[1].x0.size(), 8u);
  // the chords are one mean chord long
  const double chord_mm = 1e3 * blowfly()["summary"]["mean_chord_m"].get<double>();
  for (const auto &s : f.segments)
    for (std::size_t i = 0; i < s.x0.size(); ++i)
      EXPECT_NEAR(std::hypot(s.x1[i] - s.x0[i], s.y1[i] - s.y0[i]), chord_mm, 1e-6);
}

TEST(RunFigure, FootnoteNamesTheRun) {
  PlotOptions o = small_plot();
  o.footnote = "run 12";
  const render::Figure f = run_figure(blowfly(), "power", o);
  EXPECT_EQ(f.footnote.rfind("run 12 \xC2\xB7 blowfly-lehmann \xC2\xB7 spec ", 0), 0u)
      << f.footnote;
  EXPECT_TRUE(ends_with(f.footnote, "\xC2\xB7 wingbeat")) << f.footnote;
  EXPECT_NE(f.footnote.find(blowfly()["metadata"]["spec_hash"].get<std::string>()),
            std::string::npos);
}

TEST(RunFigure, RendersToAPngOfTheRequestedSize) {
  for (const auto &p : run_plot_catalog(blowfly())) {
    const std::string bytes = png(run_figure(blowfly(), p.name, small_plot()));
    const render::DecodedPng d = render::decode_png(bytes);
    EXPECT_EQ(d.width, 400) << p.name;
    EXPECT_EQ(d.height, 260) << p.name;
  }
}

TEST(CheckOptions, Limits) {
  PlotOptions o;
  EXPECT_NO_THROW(check_options(o));
  auto pointer_for = [](auto change) {
    PlotOptions p;
    change(p);
    return error_pointer([&] { check_options(p); });
  };
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.width_px = 100; }), "/width");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.width_px = 4001; }), "/width");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.height_px = 149; }), "/height");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.height_px = 5000; }), "/height");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.cycles = 0; }), "/cycles");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.cycles = 21; }), "/cycles");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.cycles = -3; }), "/cycles");
  EXPECT_EQ(pointer_for([](PlotOptions &p) { p.quantities.assign(9, "t_s"); }), "/quantities");
  for (auto change :
       {+[](PlotOptions &p) { p.width_px = 200; }, +[](PlotOptions &p) { p.width_px = 4000; },
        +[](PlotOptions &p) { p.height_px = 150; }, +[](PlotOptions &p) { p.cycles = 20; },
        +[](PlotOptions &p) { p.quantities.assign(8, "t_s"); }}) {
    PlotOptions p;
    change(p);
    EXPECT_NO_THROW(check_options(p));
  }
}

// ---- sweeps ----

Json two_parameter_sweep() {
  return {{"id", 1},
          {"mode", "grid"},
          {"parameters",
           {{{"path", "/kinematics/frequency_hz"}, {"values", {100, 150, 200}}},
            {{"path", "/simulation/blades"}, {"values", {5, 10}}}}}};
}

constexpr double kForce = 2e-8; // vertical force = kForce f^2 (1 + b / 100): below 1 mN

// grid members (frequency x blades), the last parameter fastest; member 3 (150 Hz, 10 blades)
// failed: null outputs
Json two_parameter_table(bool with_failure = true) {
  Json rows = Json::array();
  int index = 0;
  for (double f : {100.0, 150.0, 200.0})
    for (int b : {5, 10}) {
      Json r = {{"index", index},
                {"run_id", index + 2},
                {"status", "succeeded"},
                {"/kinematics/frequency_hz", f},
                {"/simulation/blades", b},
                {"vertical_force_mean_N", kForce * f * f * (1 + 0.01 * b)},
                {"total_power_mean_W", 6.7e-10 * f * f * f}};
      if (with_failure && index == 3) {
        r["status"] = "failed";
        r["vertical_force_mean_N"] = nullptr;
        r["total_power_mean_W"] = nullptr;
      }
      rows.push_back(r);
      ++index;
    }
  return {{"sweep_id", 1},
          {"columns",
           {"index", "run_id", "status", "/kinematics/frequency_hz", "/simulation/blades",
            "vertical_force_mean_N", "total_power_mean_W"}},
          {"rows", rows}};
}

SweepPlotOptions small_sweep() {
  SweepPlotOptions o;
  o.width_px = 400;
  o.height_px = 260;
  return o;
}

TEST(SweepFigure, OneLinePerValueOfTheSecondParameter) {
  const render::Figure f =
      sweep_figure(two_parameter_sweep(), two_parameter_table(), small_sweep());
  EXPECT_EQ(f.title, "vertical force mean over the sweep");
  EXPECT_EQ(f.x.label, "/kinematics/frequency_hz (Hz)");
  EXPECT_EQ(f.y.label, "vertical force mean (" + kMicro + "N)");
  EXPECT_TRUE(f.x.integer_ticks);
  ASSERT_EQ(f.lines.size(), 2u);
  EXPECT_EQ(f.lines[0].label, "/simulation/blades = 5");
  EXPECT_EQ(f.lines[1].label, "/simulation/blades = 10");
  // member 3 (150 Hz, 10 blades) has no value: left out
  EXPECT_EQ(f.lines[0].x, (std::vector<double>{100, 150, 200}));
  EXPECT_EQ(f.lines[1].x, (std::vector<double>{100, 200}));
  EXPECT_NEAR(f.lines[0].y[0], 1e6 * kForce * 1e4 * 1.05, 1e-6);
  EXPECT_NE(f.footnote.find("5 members, 1 without a value"), std::string::npos) << f.footnote;
}

TEST(SweepFigure, ChosenAxesAndOutput) {
  SweepPlotOptions o = small_sweep();
  o.x = "/simulation/blades";
  o.y = "total_power_mean_W";
  o.footnote = "sweep 1";
  const render::Figure f = sweep_figure(two_parameter_sweep(), two_parameter_table(), o);
  EXPECT_EQ(f.title, "total power mean over the sweep");
  EXPECT_EQ(f.x.label, "/simulation/blades");
  EXPECT_TRUE(ends_with(f.y.label, "(mW)")) << f.y.label;
  ASSERT_EQ(f.lines.size(), 3u); // one per frequency
  EXPECT_EQ(f.lines[0].label, "/kinematics/frequency_hz = 100 Hz");
  EXPECT_EQ(f.lines[1].x.size(), 1u); // 150 Hz: only 5 blades succeeded
  EXPECT_EQ(f.footnote.rfind("sweep 1 \xC2\xB7 5 members", 0), 0u) << f.footnote;
}

TEST(SweepFigure, DefaultOutputWithoutVerticalForce) {
  Json table = two_parameter_table();
  for (auto &r : table["rows"])
    r.erase("vertical_force_mean_N");
  const render::Figure f = sweep_figure(two_parameter_sweep(), table, small_sweep());
  EXPECT_EQ(f.title, "total power mean over the sweep");
}

TEST(SweepFigure, OneParameterIsOneUnlabelledLine) {
  const Json sweep = {
      {"parameters", {{{"path", "/kinematics/frequency_hz"}, {"values", {100, 150}}}}}};
  const Json table = {
      {"rows",
       {{{"index", 0}, {"/kinematics/frequency_hz", 100}, {"vertical_force_mean_N", 1e-4}},
        {{"index", 1}, {"/kinematics/frequency_hz", 150}, {"vertical_force_mean_N", 2e-4}},
        {{"index", 2}, {"/kinematics/frequency_hz", 125.5}, {"vertical_force_mean_N", 1.5e-4}}}}};
  const render::Figure f = sweep_figure(sweep, table, small_sweep());
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_TRUE(f.lines[0].label.empty());
  EXPECT_EQ(f.lines[0].x, (std::vector<double>{100, 125.5, 150})); // sorted
  EXPECT_FALSE(f.x.integer_ticks);                                 // 125.5
}

TEST(SweepFigure, AllMembersWithoutValues) {
  // no member has succeeded yet (or all failed): an empty plot that says so
  Json table = two_parameter_table();
  for (auto &r : table["rows"]) {
    r["vertical_force_mean_N"] = nullptr;
    r["status"] = "failed";
  }
  SweepPlotOptions o = small_sweep();
  o.y = "vertical_force_mean_N";
  const render::Figure f = sweep_figure(two_parameter_sweep(), table, o);
  EXPECT_TRUE(f.lines.empty());
  EXPECT_NE(f.footnote.find("0 members, 6 without a value"), std::string::npos) << f.footnote;
  EXPECT_FALSE(png(f).empty()); // still renders
}

TEST(SweepFigure, AYNoSucceededMemberHasIsRefused) {
  Json table = two_parameter_table();
  SweepPlotOptions o = small_sweep();
  o.y = "no_such_summary_value_N";
  try {
    sweep_figure(two_parameter_sweep(), table, o);
    FAIL() << "an unknown y was accepted";
  } catch (const wb::SimError &e) {
    ASSERT_FALSE(e.problems().empty());
    EXPECT_EQ(e.problems().front().pointer, "/y");
  }
}

constexpr double kMicroForce = 1e6 * kForce; // the map's values are in uN

double field_at(const render::Field &fd, int i, int j) {
  return fd.values[std::size_t(j) * std::size_t(fd.nx) + std::size_t(i)];
}

TEST(SweepFigure, MapOverBothParameters) {
  SweepPlotOptions o = small_sweep();
  o.map = true;
  const render::Figure f = sweep_figure(two_parameter_sweep(), two_parameter_table(false), o);
  ASSERT_TRUE(f.field);
  const render::Field &fd = *f.field;
  EXPECT_EQ(fd.nx, 64);
  EXPECT_EQ(fd.ny, 64);
  ASSERT_EQ(fd.values.size(), 64u * 64u);
  EXPECT_EQ(fd.x0, 100);
  EXPECT_EQ(fd.x1, 200);
  EXPECT_EQ(fd.y0, 5);
  EXPECT_EQ(fd.y1, 10);
  EXPECT_EQ(fd.colorbar_label, "vertical force mean (" + kMicro + "N)"); // scaled like lines
  EXPECT_EQ(f.title, "vertical force mean over the sweep");
  EXPECT_EQ(f.x.label, "/kinematics/frequency_hz (Hz)");
  EXPECT_EQ(f.y.label, "/simulation/blades");
  EXPECT_TRUE(f.lines.empty());
  // the corners are members
  EXPECT_NEAR(field_at(fd, 0, 0), kMicroForce * 1e4 * 1.05, 1e-6);
  EXPECT_NEAR(field_at(fd, 63, 0), kMicroForce * 4e4 * 1.05, 1e-6);
  EXPECT_NEAR(field_at(fd, 0, 63), kMicroForce * 1e4 * 1.10, 1e-6);
  EXPECT_NEAR(field_at(fd, 63, 63), kMicroForce * 4e4 * 1.10, 1e-6);
  // bilinear between members: linear in blades, piecewise linear in frequency
  for (int j = 0; j < 64; j += 9)
    for (int i = 0; i < 64; i += 7) {
      const double q = 100 + 100.0 * i / 63, b = 5 + 5.0 * j / 63;
      const double f0 = q < 150 ? 100 : 150, t = (q - f0) / 50;
      const double expected =
          kMicroForce * ((1 - t) * f0 * f0 + t * (f0 + 50) * (f0 + 50)) * (1 + 0.01 * b);
      EXPECT_NEAR(field_at(fd, i, j), expected, 1e-6) << i << " " << j;
    }
  EXPECT_NE(f.footnote.find("6 members"), std::string::npos) << f.footnote;
  EXPECT_NE(f.footnote.find("bilinear"), std::string::npos) << f.footnote;
  const render::DecodedPng d = render::decode_png(png(f));
  EXPECT_EQ(d.width, 400);
  EXPECT_EQ(d.height, 260);
}

TEST(SweepFigure, MapLeavesCellsAroundAMissingMemberEmpty) {
  SweepPlotOptions o = small_sweep();
  o.map = true;
  const render::Figure f = sweep_figure(two_parameter_sweep(), two_parameter_table(), o);
  ASSERT_TRUE(f.field);
  EXPECT_TRUE(std::isnan(field_at(*f.field, 32, 50))); // next to (150 Hz, 10 blades)
  EXPECT_NE(f.footnote.find("5 members, 1 without a value"), std::string::npos) << f.footnote;
  EXPECT_FALSE(png(f).empty());
}

// Regression (found by this suite): the resampling multiplies a
// missing member's NaN by its weight even where the weight is zero, so one failed member
// blanks every cell it touches completely, also the members' own nodes: here the whole map
// of a 3 x 2 sweep with one failed member is NaN, although 5 members have values.
TEST(SweepFigure, MissingMemberBlanksOnlyItsNeighbourhood) {
  SweepPlotOptions o = small_sweep();
  o.map = true;
  const render::Figure f = sweep_figure(two_parameter_sweep(), two_parameter_table(), o);
  ASSERT_TRUE(f.field);
  const render::Field &fd = *f.field;
  EXPECT_NEAR(field_at(fd, 0, 0), kMicroForce * 1e4 * 1.05, 1e-6);   // member (100 Hz, 5)
  EXPECT_NEAR(field_at(fd, 63, 0), kMicroForce * 4e4 * 1.05, 1e-6);  // member (200 Hz, 5)
  EXPECT_NEAR(field_at(fd, 63, 63), kMicroForce * 4e4 * 1.10, 1e-6); // member (200 Hz, 10)
  int finite = 0;
  for (double v : fd.values)
    finite += std::isfinite(v) ? 1 : 0;
  EXPECT_GT(finite, 64) << "of " << fd.values.size() << " samples";
}

TEST(SweepFigure, MapNeedsTwoParametersWithTwoValuesEach) {
  SweepPlotOptions o = small_sweep();
  o.map = true;
  const Json one = {
      {"parameters", {{{"path", "/kinematics/frequency_hz"}, {"values", {100, 150}}}}}};
  EXPECT_EQ(error_pointer([&] { sweep_figure(one, two_parameter_table(), o); }), "/kind");
  Json table = two_parameter_table();
  Json rows = Json::array();
  for (const auto &r : table["rows"])
    if (r["/simulation/blades"] == 5)
      rows.push_back(r);
  table["rows"] = rows;
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), table, o); }), "/kind");
}

TEST(SweepFigure, BadChoicesAreNamed) {
  SweepPlotOptions o = small_sweep();
  o.x = "/kinematics/phase";
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), two_parameter_table(), o); }),
            "/x");
  o = small_sweep();
  o.series = "/insect/body/mass_kg";
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), two_parameter_table(), o); }),
            "/series");
  o = small_sweep();
  o.x = o.series = "/simulation/blades";
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), two_parameter_table(), o); }),
            "/series");
  o = small_sweep();
  o.map = true;
  o.series = "/kinematics/frequency_hz"; // the default x
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), two_parameter_table(), o); }),
            "/series");
  EXPECT_EQ(error_pointer([&] {
              sweep_figure({{"parameters", Json::array()}}, two_parameter_table(), small_sweep());
            }),
            "/parameters");
  o = small_sweep();
  o.width_px = 100;
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), two_parameter_table(), o); }),
            "/width");
}

// Regression (found by this suite): sweep_figure reports a bad
// height with the pointer "/width" (check_options says "/height").
TEST(SweepFigure, BadHeightIsNamedHeight) {
  SweepPlotOptions o = small_sweep();
  o.height_px = 100;
  EXPECT_EQ(error_pointer([&] { sweep_figure(two_parameter_sweep(), two_parameter_table(), o); }),
            "/height");
}

} // namespace
} // namespace wb::report

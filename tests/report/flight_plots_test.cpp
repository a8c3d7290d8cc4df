// The plots of flight-dynamics and pitch-control results (report/run_plots.hpp, docs/API.md
// "Flight and control results"): real runs of the flight and control presets on small grids,
// their catalogs per analysis kind, the figures' data, labels with units, and PNGs of the
// requested size; hand-edited documents for the unstable cells of a delay map and broken input.
#include "report/report_support.hpp"
#include "report/run_plots.hpp"

#include "render/png.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <set>

namespace wb::report::flight_plots_test {
namespace {

using test_support::ends_with;
using test_support::error_pointer;
using test_support::small_plot;

// the result document of a small run, computed once per spec
const Json &run_doc(const Json &spec) {
  static std::map<std::string, Json> cache;
  const std::string key = spec.dump();
  if (auto it = cache.find(key); it != cache.end())
    return it->second;
  const RunConfig cfg = load_config(spec, ".");
  const RunResult r = run_spec(cfg);
  EXPECT_EQ(r.status, RunStatus::kSucceeded) << spec.dump() << ": " << r.error;
  return cache[key] = result_document(cfg, r);
}

const Json &stability() {
  return run_doc({{"preset", "hawkmoth-hover-stability"},
                  {"flight", {{"samples_per_cycle", 64}, {"step_study", {0.02}}}}});
}
const Json &trim_only() {
  return run_doc({{"preset", "fruitfly-hover-stability"},
                  {"flight", {{"analysis", "trim"}, {"samples_per_cycle", 64}}}});
}
const Json &free_flight() {
  return run_doc({{"preset", "fruitfly-free-flight"},
                  {"flight", {{"samples_per_cycle", 64}, {"free_flight", {{"cycles", 3}}}}},
                  {"simulation", {{"steps_per_cycle", 40}}}});
}
const Json &linear() {
  return run_doc({{"preset", "hawkmoth-pitch-control"},
                  {"control",
                   {{"map",
                     {{"K_theta_plus", {{"min", 0}, {"max", 3}, {"points", 11}}},
                      {"K_thetadot_plus", {{"min", 0}, {"max", 3}, {"points", 11}}}}}}}});
}
const Json &delay_map() {
  return run_doc({{"preset", "hawkmoth-delay-map"},
                  {"control",
                   {{"delay_map", {{"points_tau_theta", 5}, {"points_tau_thetadot", 5}}},
                    {"simulation", {{"cycles", 10}}}}}});
}
const Json &delayed() {
  return run_doc({{"preset", "hawkmoth-pitch-control"},
                  {"control",
                   {{"analysis", "delayed_response"},
                    {"delays", {{"tau_theta_cycles", 1}, {"tau_thetadot_cycles", 0.25}}},
                    {"simulation", {{"cycles", 10}}}}}});
}
// a fit to samples of the delayed response: the fitted model should follow them
const Json &fit() {
  static const Json spec = [] {
    const Json &cols = delayed()["time_series"]["columns"];
    Json t = Json::array(), x = Json::array(), th = Json::array();
    for (std::size_t i = 0; i < cols["t_s"]["values"].size(); i += 10) {
      t.push_back(cols["t_s"]["values"][i]);
      x.push_back(cols["x_m"]["values"][i]);
      th.push_back(cols["theta_deg"]["values"][i].get<double>() * M_PI / 180);
    }
    return Json{{"preset", "hawkmoth-pitch-control"},
                {"control",
                 {{"analysis", "fit"},
                  {"delays", {{"tau_theta_cycles", 1}, {"tau_thetadot_cycles", 0.25}}},
                  {"trajectory", {{"t_s", t}, {"x_m", x}, {"theta_rad", th}}}}}};
  }();
  return run_doc(spec);
}
const Json &passive() {
  return run_doc({{"preset", "hawkmoth-passive-coefficients"},
                  {"control", {{"passive_sweeps", {{"samples_per_cycle", 64}}}}}});
}

std::vector<std::string> names_of(const Json &doc) {
  std::vector<std::string> out;
  for (const auto &p : run_plot_catalog(doc))
    out.push_back(p.name);
  return out;
}

const render::Line *line_labelled(const render::Figure &f, const std::string &start) {
  for (const auto &ln : f.lines)
    if (ln.label.rfind(start, 0) == 0)
      return &ln;
  return nullptr;
}

// every plot of the catalog renders a PNG of the requested size
void expect_pngs(const Json &doc) {
  for (const auto &p : run_plot_catalog(doc)) {
    SCOPED_TRACE(p.name);
    EXPECT_FALSE(p.title.empty());
    EXPECT_NE(p.title.find("seed 00"), std::string::npos) << p.title; // cites the seed
    const render::DecodedPng d = render::decode_png(png(run_figure(doc, p.name, small_plot())));
    EXPECT_EQ(d.width, 400);
    EXPECT_EQ(d.height, 260);
  }
}

TEST(FlightPlots, CatalogPerKind) {
  using V = std::vector<std::string>;
  EXPECT_EQ(names_of(stability()), (V{"eigenvalues", "pole_loci"}));
  EXPECT_EQ(names_of(trim_only()), V{});
  EXPECT_EQ(names_of(free_flight()), (V{"response", "response_attitude", "response_rates"}));
  EXPECT_EQ(names_of(linear()), (V{"eigenvalues", "stability_map"}));
  EXPECT_EQ(names_of(delay_map()), (V{"eigenvalues", "delay_map"}));
  EXPECT_EQ(names_of(delayed()),
            (V{"eigenvalues", "response", "response_rates", "response_velocity"}));
  EXPECT_EQ(names_of(fit()), (V{"eigenvalues", "response", "response_position"}));
  EXPECT_EQ(names_of(passive()), (V{"passive_advance", "passive_pitch_rate", "passive_psi_add"}));
}

TEST(FlightPlots, EveryPlotRendersAPngOfTheRequestedSize) {
  for (const Json *doc :
       {&stability(), &free_flight(), &linear(), &delay_map(), &delayed(), &fit(), &passive()})
    expect_pngs(*doc);
}

// a time series of a flight or control run is not a wingbeat cycle: none of the quasi-steady
// plots (whose kinematics plot would take theta_deg for the deviation angle)
TEST(FlightPlots, QuasiSteadyPlotsAreNotOfferedOrDrawn) {
  ASSERT_TRUE(free_flight()["time_series"]["columns"].contains("theta_deg"));
  for (const Json *doc : {&free_flight(), &delayed(), &trim_only()}) {
    EXPECT_EQ(error_pointer([&] { run_figure(*doc, "kinematics", small_plot()); }), "/name");
    EXPECT_EQ(error_pointer([&] { run_figure(*doc, "stroke", small_plot()); }), "/name");
  }
  // a plot of another analysis kind
  EXPECT_EQ(error_pointer([&] { run_figure(free_flight(), "response_position", small_plot()); }),
            "/name");
  EXPECT_EQ(error_pointer([&] { run_figure(linear(), "nonsense", small_plot()); }), "/name");
  // a plot whose data the result lacks names the member
  EXPECT_EQ(error_pointer([&] { run_figure(trim_only(), "eigenvalues", small_plot()); }),
            "/analysis/stability/longitudinal/modes");
  EXPECT_EQ(error_pointer([&] { run_figure(linear(), "delay_map", small_plot()); }),
            "/analysis/delay_map");
  EXPECT_EQ(error_pointer([&] { run_figure(delay_map(), "stability_map", small_plot()); }),
            "/analysis/stability_map");
  EXPECT_EQ(error_pointer([&] { run_figure(linear(), "pole_loci", small_plot()); }),
            "/analysis/stability/longitudinal/pole_loci");
  EXPECT_EQ(error_pointer([&] { run_figure(linear(), "passive_advance", small_plot()); }),
            "/tables/passive_advance_ratio");
}

TEST(FlightPlots, StabilityEigenvaluesShowBothPlanes) {
  const render::Figure f = run_figure(stability(), "eigenvalues", small_plot());
  EXPECT_NE(f.title.find("seed 001 Fig. 3"), std::string::npos) << f.title;
  EXPECT_EQ(f.x.label, "Re(\xCE\xBB) (1/s)");
  EXPECT_EQ(f.y.label, "Im(\xCE\xBB) (1/s)");
  const render::Line *lon = line_labelled(f, "longitudinal modes");
  const render::Line *lat = line_labelled(f, "lateral modes");
  ASSERT_TRUE(lon && lat);
  EXPECT_EQ(lon->x.size(), 4u); // a 4 x 4 system each, conjugate pairs drawn twice
  EXPECT_EQ(lat->x.size(), 4u);
  EXPECT_FALSE(lat->draw_line); // markers, not a locus
  // the summary's eigenvalues are among the points
  const Json &s = stability()["summary"];
  for (int k = 1; k <= 3; ++k) {
    const std::string p = "longitudinal_mode" + std::to_string(k) + "_";
    const double re = s[p + "real_per_s"].get<double>(), im = s[p + "imag_per_s"].get<double>();
    bool found = false;
    for (std::size_t i = 0; i < lon->x.size(); ++i)
      found =
          found || (std::abs(lon->x[i] - re) < 1e-9 && std::abs(lon->y[i] - std::abs(im)) < 1e-9);
    EXPECT_TRUE(found) << p;
  }
  bool labelled = false;
  for (const auto &a : f.annotations)
    labelled = labelled || a.text.find("lon 1") != std::string::npos;
  EXPECT_TRUE(labelled);
  EXPECT_EQ(f.region_label, "stable (Re \xCE\xBB < 0)");
}

TEST(FlightPlots, PoleLociAreNineBranchedLociFromTheNominalPoles) {
  const render::Figure f = run_figure(stability(), "pole_loci", small_plot());
  EXPECT_NE(f.title.find("seed 001 Fig. 3"), std::string::npos) << f.title;
  const Json &loci = stability()["analysis"]["stability"]["longitudinal"]["pole_loci"];
  ASSERT_EQ(loci.size(), 9u);
  const render::Line *nominal = line_labelled(f, "nominal poles");
  ASSERT_TRUE(nominal);
  EXPECT_EQ(nominal->x.size(), 4u);
  for (const auto &L : loci) {
    const std::string name = L["derivative"];
    SCOPED_TRACE(name);
    const render::Line *ln = nullptr;
    for (const auto &l : f.lines)
      if (l.label == name)
        ln = &l;
    ASSERT_TRUE(ln);
    const std::size_t factors = L["factors"].size();
    EXPECT_DOUBLE_EQ(L["factors"].back().get<double>(), 2.5);
    ASSERT_EQ(ln->x.size(), 4 * factors + 3); // four branches, three NaN breaks
    // each branch starts at a nominal pole and moves by small steps (no jumps between poles)
    for (std::size_t b = 0; b < 4; ++b) {
      const std::size_t at = b * (factors + 1);
      bool starts = false;
      for (std::size_t i = 0; i < nominal->x.size(); ++i)
        starts = starts || (std::abs(ln->x[at] - nominal->x[i]) < 1e-9 &&
                            std::abs(ln->y[at] - nominal->y[i]) < 1e-9);
      EXPECT_TRUE(starts) << "branch " << b;
      if (b < 3) {
        EXPECT_TRUE(std::isnan(ln->x[at + factors]));
      }
    }
  }
  // distinct colour and shape for each derivative
  std::set<std::pair<std::uint32_t, int>> styles;
  for (const auto &l : f.lines)
    if (l.label.size() == 3 && l.label[1] == '_')
      styles.insert({(std::uint32_t(l.color.r) << 16) | (std::uint32_t(l.color.g) << 8) | l.color.b,
                     int(l.marker)});
  EXPECT_EQ(styles.size(), 9u);
}

TEST(FlightPlots, ControlEigenvaluesAreClosedAndOpenLoopOfTable4) {
  const render::Figure f = run_figure(linear(), "eigenvalues", small_plot());
  EXPECT_NE(f.title.find("seed 003"), std::string::npos);
  const render::Line *closed = line_labelled(f, "closed loop");
  const render::Line *open = line_labelled(f, "open loop");
  ASSERT_TRUE(closed && open);
  ASSERT_EQ(closed->x.size(), 4u);
  EXPECT_EQ(open->x.size(), 4u);
  // seed 003 Table 4: 0, -16.0, -8.60 +/- 14.80i 1/s
  auto near = [&](double re, double im) {
    for (std::size_t i = 0; i < closed->x.size(); ++i)
      if (std::abs(closed->x[i] - re) < 0.3 && std::abs(closed->y[i] - im) < 0.3)
        return true;
    return false;
  };
  EXPECT_TRUE(near(0, 0));
  EXPECT_TRUE(near(-16.0, 0));
  EXPECT_TRUE(near(-8.6, 14.8));
  EXPECT_TRUE(near(-8.6, -14.8));
  // labels at the same point are joined: closed mode 1 and open mode 2 are both at 0
  bool joined = false;
  for (const auto &a : f.annotations)
    joined = joined || (a.text.find(", ") != std::string::npos && std::abs(a.x) < 1e-9);
  EXPECT_TRUE(joined);
}

TEST(FlightPlots, StabilityMapIsADivergingFieldWithItsZeroContour) {
  const render::Figure f = run_figure(linear(), "stability_map", small_plot());
  EXPECT_NE(f.title.find("seed 003 Fig. 12"), std::string::npos) << f.title;
  ASSERT_TRUE(f.field);
  EXPECT_EQ(f.field->nx, 11);
  EXPECT_EQ(f.field->ny, 11);
  EXPECT_EQ(f.field->map, render::Colormap::kDiverging);
  EXPECT_NE(f.field->colorbar_label.find("(1/s)"), std::string::npos);
  EXPECT_NE(f.x.label.find("K_thetadot_plus"), std::string::npos) << f.x.label;
  EXPECT_NE(f.y.label.find("K_theta_plus"), std::string::npos) << f.y.label;
  // value(i, j) is the grid's row j (K_theta+), column i (K_thetadot+)
  const Json &g = linear()["analysis"]["stability_map"]["max_real_per_s"];
  EXPECT_DOUBLE_EQ(f.field->values[3 * 11 + 7], g[3][7].get<double>());
  // the preset's map has stable and unstable gains: the boundary is drawn
  ASSERT_EQ(f.segments.size(), 1u);
  EXPECT_GT(f.segments[0].x0.size(), 3u);
  for (std::size_t k = 0; k < f.segments[0].x0.size(); ++k) {
    EXPECT_GE(f.segments[0].x0[k], 0);
    EXPECT_LE(f.segments[0].x0[k], 3);
  }
  // the run's own gains are marked
  const render::Line *own = line_labelled(f, "this run's gains");
  ASSERT_TRUE(own);
  EXPECT_NEAR(own->x[0], linear()["analysis"]["model"]["K_thetadot"]["plus"].get<double>(), 1e-12);
}

TEST(FlightPlots, DelayMapMasksUnstableCells) {
  const render::Figure f = run_figure(delay_map(), "delay_map", small_plot());
  EXPECT_NE(f.title.find("seed 003"), std::string::npos);
  EXPECT_NE(f.title.find("Fig. 14"), std::string::npos);
  ASSERT_TRUE(f.field);
  EXPECT_EQ(f.field->nx, 5);
  EXPECT_EQ(f.field->ny, 5);
  EXPECT_EQ(f.field->colorbar_label, "RMS pitch error (deg)");
  EXPECT_TRUE(ends_with(f.x.label, "(wingbeats)")) << f.x.label;
  EXPECT_TRUE(ends_with(f.y.label, "(wingbeats)")) << f.y.label;
  // x is tau_theta (the grid's rows): value(i, j) = rms[i][j]
  const Json &rms = delay_map()["analysis"]["delay_map"]["rms_pitch_error_deg"];
  EXPECT_DOUBLE_EQ(f.field->values[2 * 5 + 4], rms[4][2].get<double>());
  EXPECT_TRUE(f.field->mask.empty()); // the small map is stable everywhere
  EXPECT_TRUE(f.regions.empty());

  // two cells made unstable: masked, named in the legend, out of the colour range
  Json doc = delay_map();
  doc["analysis"]["delay_map"]["unstable"][4][4] = 1;
  doc["analysis"]["delay_map"]["unstable"][4][3] = 1;
  doc["analysis"]["delay_map"]["rms_pitch_error_deg"][4][4] = 1e6;
  const render::Figure u = run_figure(doc, "delay_map", small_plot());
  ASSERT_EQ(u.field->mask.size(), 25u);
  EXPECT_EQ(u.field->mask[4 * 5 + 4], 1);
  EXPECT_EQ(u.field->mask[3 * 5 + 4], 1);
  EXPECT_EQ(u.field->mask[0], 0);
  EXPECT_NE(u.region_label.find("unstable"), std::string::npos) << u.region_label;
  EXPECT_NE(u.region_label.find("2 of 25"), std::string::npos) << u.region_label;
  ASSERT_TRUE(u.field->vmax);
  EXPECT_LT(*u.field->vmax, 1e5);
  EXPECT_EQ(render::decode_png(png(u)).width, 400);
}

TEST(FlightPlots, ResponsesOverWingbeats) {
  {
    const render::Figure f = run_figure(free_flight(), "response", small_plot());
    EXPECT_NE(f.title.find("seed 001 Fig. 8"), std::string::npos);
    EXPECT_EQ(f.x.label, "time (wingbeats)");
    EXPECT_EQ(f.y.label, "velocity (m/s)");
    ASSERT_EQ(f.lines.size(), 2u); // u and w (longitudinal)
    ASSERT_TRUE(f.x.min && f.x.max);
    EXPECT_NEAR(*f.x.min, 0, 1e-9);
    EXPECT_NEAR(*f.x.max, 3, 1e-6);
    EXPECT_EQ(run_figure(free_flight(), "response_attitude", small_plot()).y.label, "angle (deg)");
    EXPECT_EQ(run_figure(free_flight(), "response_rates", small_plot()).y.label,
              "angular velocity (deg/s)");
  }
  {
    const render::Figure f = run_figure(delayed(), "response", small_plot());
    EXPECT_EQ(f.y.label, "pitch error (deg)");
    ASSERT_EQ(f.lines.size(), 1u);
    // starts at the 20 deg disturbance, over the 10 simulated wingbeats
    EXPECT_NEAR(f.lines[0].y.front(), 20, 1e-6);
    EXPECT_NEAR(*f.x.max, 10, 1e-6);
    EXPECT_NE(f.footnote.find("tau_theta 1"), std::string::npos) << f.footnote;
  }
  {
    const render::Figure f = run_figure(fit(), "response", small_plot());
    EXPECT_NE(f.title.find("seed 003 Fig. 11"), std::string::npos);
    ASSERT_EQ(f.lines.size(), 2u);
    EXPECT_FALSE(f.lines[0].draw_line); // measured: markers
    EXPECT_NE(f.lines[0].marker, render::Marker::kNone);
    EXPECT_TRUE(f.lines[1].draw_line); // fitted model: a line
    // the fit follows the data it was made from
    for (std::size_t i = 0; i < f.lines[0].y.size(); ++i)
      EXPECT_NEAR(f.lines[0].y[i], f.lines[1].y[i], 0.5) << i;
    EXPECT_EQ(run_figure(fit(), "response_position", small_plot()).y.label.back(), ')');
  }
}

TEST(FlightPlots, ResponseOptions) {
  PlotOptions o = small_plot();
  o.quantities = {"q_deg_s"};
  const render::Figure f = run_figure(free_flight(), "response", o);
  EXPECT_EQ(f.title, "Time series");
  EXPECT_EQ(f.y.label, "q (deg/s)");
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_EQ(f.lines[0].label, "pitch rate q (nose up +)");
  o.quantities = {"u_m_s", "theta_deg"};
  EXPECT_EQ(error_pointer([&] { run_figure(free_flight(), "response", o); }), "/quantities/1");
  o.quantities = {"no_such_column"};
  EXPECT_EQ(error_pointer([&] { run_figure(free_flight(), "response", o); }), "/quantities/0");
  o = small_plot();
  o.cycles = 2;
  EXPECT_EQ(error_pointer([&] { run_figure(free_flight(), "response", o); }), "/cycles");
  EXPECT_EQ(error_pointer([&] { run_figure(linear(), "stability_map", o); }), "/cycles");
  o = small_plot();
  o.quantities = {"t_s"};
  for (const char *name : {"eigenvalues", "stability_map"})
    EXPECT_EQ(error_pointer([&] { run_figure(linear(), name, o); }), "/quantities") << name;
  EXPECT_EQ(error_pointer([&] { run_figure(passive(), "passive_advance", o); }), "/quantities");
}

TEST(FlightPlots, PassiveSweepsInSeed003PlusUnits) {
  const Json &doc = passive();
  const double F = doc["analysis"]["model"]["scales"]["force_N"].get<double>(),
               M = doc["analysis"]["model"]["scales"]["torque_N_m"].get<double>();
  const struct {
    const char *plot, *table, *column, *fig;
  } cases[] = {
      {"passive_advance", "passive_advance_ratio", "advance_ratio", "Fig. 10B"},
      {"passive_pitch_rate", "passive_pitch_rate", "pitch_rate_deg_per_stroke", "Fig. 10C"},
      {"passive_psi_add", "passive_psi_add", "psi_add_deg", "Fig. 10A"}};
  for (const auto &c : cases) {
    SCOPED_TRACE(c.plot);
    const render::Figure f = run_figure(doc, c.plot, small_plot());
    EXPECT_NE(f.title.find(c.fig), std::string::npos) << f.title;
    EXPECT_NE(f.y.label.find("non-dimensional"), std::string::npos) << f.y.label;
    EXPECT_EQ(f.x.label.back(), ')') << f.x.label;
    ASSERT_EQ(f.lines.size(), 2u);
    const Json &cols = doc["tables"][c.table]["columns"];
    const std::size_t n = cols[c.column]["values"].size();
    EXPECT_EQ(n, 7u);
    ASSERT_EQ(f.lines[0].y.size(), n);
    ASSERT_EQ(f.lines[1].y.size(), n);
    // the lines are sorted by x, as the table is
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(f.lines[0].y[i], cols["horizontal_force_N"]["values"][i].get<double>() / F, 1e-9);
      EXPECT_NEAR(f.lines[1].y[i], cols["pitch_moment_Nm"]["values"][i].get<double>() / M, 1e-9);
    }
    EXPECT_NE(f.footnote.find("\xCF\x81U\xC2\xB2Rc = "), std::string::npos) << f.footnote;
  }
  // seed 003: backward flight (J < 0) pitches the moth down less than forward: the moment rises
  // with J (K_xdot_theta), the horizontal force falls (the flapping counter-force X_xdot)
  const render::Figure a = run_figure(doc, "passive_advance", small_plot());
  EXPECT_LT(a.lines[0].y.back(), a.lines[0].y.front());
  EXPECT_GT(a.lines[1].y.back(), a.lines[1].y.front());
}

TEST(FlightPlots, HandMadeDocumentsWithoutPartsDoNotBreakTheCatalog) {
  // an analysis without modes or grids: nothing to plot, and no exception
  EXPECT_TRUE(run_plot_catalog({{"analysis", {{"kind", "linear"}}}}).empty());
  EXPECT_TRUE(run_plot_catalog({{"analysis", {{"kind", "stability"}, {"stability", 3}}}}).empty());
  EXPECT_TRUE(
      run_plot_catalog({{"analysis", {{"kind", "stability"}, {"stability", Json::array()}}}})
          .empty());
  EXPECT_TRUE(
      run_plot_catalog({{"analysis", {{"kind", "delay_map"}, {"delay_map", {1, 2}}}}}).empty());
  // an analysis without a kind is not a flight result: the quasi-steady catalog (empty here)
  EXPECT_TRUE(run_plot_catalog({{"analysis", {{"modes", 1}}}}).empty());
  // a summary without the standard keys and no time series at all
  Json doc = linear();
  doc.erase("summary");
  EXPECT_EQ(names_of(doc), (std::vector<std::string>{"eigenvalues", "stability_map"}));
  // broken grids and modes are named
  Json bad_grid = linear();
  bad_grid["analysis"]["stability_map"]["max_real_per_s"][2] = Json::array({1, 2});
  EXPECT_EQ(error_pointer([&] { run_figure(bad_grid, "stability_map", small_plot()); }),
            "/analysis/stability_map/max_real_per_s/2");
  Json bad_axis = linear();
  bad_axis["analysis"]["stability_map"]["K_theta_plus"][3] = -1;
  EXPECT_EQ(error_pointer([&] { run_figure(bad_axis, "stability_map", small_plot()); }),
            "/analysis/stability_map/K_theta_plus/3");
  // null cells (non-finite) are left blank, the rest still draws
  Json nulls = linear();
  nulls["analysis"]["stability_map"]["max_real_per_s"][0][0] = nullptr;
  const render::Figure f = run_figure(nulls, "stability_map", small_plot());
  EXPECT_TRUE(std::isnan(f.field->values[0]));
  EXPECT_EQ(render::decode_png(png(f)).height, 260);
  // modes without eigenvalues are skipped
  Json no_ev = linear();
  for (auto &m : no_ev["analysis"]["open_loop_modes"])
    m.erase("eigenvalue_per_s");
  const render::Figure e = run_figure(no_ev, "eigenvalues", small_plot());
  EXPECT_EQ(line_labelled(e, "open loop"), nullptr);
}

TEST(FlightPlots, SummaryKeysOfFlightAndControlRunsSplitTheirUnits) {
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(split_unit("closed_loop_max_real_per_s"), (P{"closed loop max real", "1/s"}));
  EXPECT_EQ(split_unit("X_u_N_s_per_m"), (P{"X u", "N s/m"}));
  EXPECT_EQ(split_unit("M_q_N_m_s_per_rad"), (P{"M q", "N m s/rad"}));
  EXPECT_EQ(split_unit("X_q_N_s_per_rad"), (P{"X q", "N s/rad"}));
  EXPECT_EQ(split_unit("M_u_N_s"), (P{"M u", "N s"}));
  EXPECT_EQ(split_unit("pitch_moment_per_psi_add_N_m_per_rad"),
            (P{"pitch moment per psi add", "N m/rad"}));
  EXPECT_EQ(split_unit("horizontal_force_per_psi_add_N_per_rad"),
            (P{"horizontal force per psi add", "N/rad"}));
  EXPECT_EQ(split_unit("pitch_moment_mean_Nm"), (P{"pitch moment mean", "N m"}));
  EXPECT_EQ(split_unit("body_mass_specific_aero_power_W_kg"),
            (P{"body mass specific aero power", "W/kg"}));
  EXPECT_EQ(split_unit("free_flight_max_pitch_rate_deg_s"),
            (P{"free flight max pitch rate", "deg/s"}));
  EXPECT_EQ(split_unit("disturbance_recovery_wingbeats"), (P{"disturbance recovery", "wingbeats"}));
  EXPECT_EQ(split_unit("delay_tolerance_tau_theta_cycles"),
            (P{"delay tolerance tau theta", "wingbeats"}));
  EXPECT_EQ(split_unit("hinge_stiffness_N_m_per_rad"), (P{"hinge stiffness", "N m/rad"}));
  // the quasi-steady keys keep their units
  EXPECT_EQ(split_unit("vertical_force_mean_N"), (P{"vertical force mean", "N"}));
  EXPECT_EQ(split_unit("pitch_moment_mean_N_m"), (P{"pitch moment mean", "N m"}));
  EXPECT_EQ(split_unit("t_s"), (P{"t", "s"}));
}

TEST(FlightPlots, SweepPlotDefaultsToTheHeadlineValueOfControlRuns) {
  const Json sweep = {
      {"parameters", {{{"path", "/control/gains/K_theta_plus"}, {"values", {0.5, 1, 2}}}}}};
  Json rows = Json::array();
  for (int i = 0; i < 3; ++i)
    rows.push_back({{"index", i},
                    {"run_id", 10 + i},
                    {"status", "succeeded"},
                    {"/control/gains/K_theta_plus", std::vector<double>{0.5, 1, 2}[std::size_t(i)]},
                    {"closed_loop_max_real_per_s", -1.0 - i},
                    {"closed_loop_mode1_imag_per_s", 0.0}});
  SweepPlotOptions o;
  o.width_px = 400;
  o.height_px = 260;
  const render::Figure f = sweep_figure(sweep, {{"columns", Json::array()}, {"rows", rows}}, o);
  EXPECT_EQ(f.y.label, "closed loop max real (1/s)");
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_EQ(f.lines[0].y, (std::vector<double>{-1, -2, -3}));
}

} // namespace
} // namespace wb::report::flight_plots_test

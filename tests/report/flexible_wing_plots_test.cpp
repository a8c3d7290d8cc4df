// The plots of flexible-wing CFD results (report/run_plots.hpp, docs/API.md "Flexible wing CFD
// runs"): one tiny run of the coarse preset (about 4 s), its catalog (eigenvalues of both
// wings, the chord pitch over the hover cycle, the deformed chords of seed 001 Fig. 6), the
// figures' data, PNGs of the requested size, and options or documents that do not fit.
#include "report/report_support.hpp"
#include "report/run_plots.hpp"

#include "render/png.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "support/common.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace wb::report::flexible_wing_plots_test {
namespace {

using test_support::error_pointer;
using test_support::plot_names;
using test_support::small_plot;

const Json &flexible() {
  static const Json doc = [] {
    const RunConfig cfg = load_config({{"preset", "fruitfly-flexible-cfd-coarse"}}, "");
    const RunResult r = run_spec(cfg);
    EXPECT_EQ(r.status, RunStatus::kSucceeded) << r.error;
    return result_document(cfg, r);
  }();
  return doc;
}

void expect_png_of_size(const render::Figure &f, int w, int h) {
  const std::string bytes = png(f);
  ASSERT_TRUE(wbtest::is_png(bytes));
  const render::DecodedPng d = render::decode_png(bytes);
  EXPECT_EQ(d.width, w);
  EXPECT_EQ(d.height, h);
  // not a blank image: text, axes and curves
  std::size_t dark = 0;
  auto byte = [&](std::size_t i) { return static_cast<unsigned char>(d.rgba[i]); };
  for (std::size_t i = 0; i + 3 < d.rgba.size(); i += 4)
    dark += byte(i) < 128 && byte(i + 1) < 128 && byte(i + 2) < 128;
  EXPECT_GT(dark, 500u);
}

TEST(FlexibleWingPlots, CatalogHasEigenvaluesPitchAndChords) {
  EXPECT_EQ(plot_names(flexible()),
            (std::vector<std::string>{"eigenvalues", "passive_pitch", "deformed_chord"}));
}

TEST(FlexibleWingPlots, EigenvaluesOfBothWings) {
  const render::Figure f = run_figure(flexible(), "eigenvalues", small_plot());
  // four eigenvalues of each wing (conjugates drawn), the flexible as crosses, the rigid as
  // diamonds
  std::size_t flex = 0, rigid = 0;
  for (const auto &ln : f.lines) {
    if (ln.label.rfind("flexible wing", 0) == 0)
      flex += ln.x.size();
    if (ln.label.rfind("rigid wing", 0) == 0)
      rigid += ln.x.size();
  }
  EXPECT_EQ(flex, 4u);
  EXPECT_EQ(rigid, 4u);
  // the points are the analysis's eigenvalues
  const Json &ev = flexible()["analysis"]["wings"]["flexible"]["eigenvalues_per_s"];
  for (const auto &ln : f.lines)
    if (ln.label.rfind("flexible wing", 0) == 0)
      for (std::size_t i = 0; i < ln.x.size(); ++i) {
        bool found = false;
        for (const auto &z : ev)
          found = found || (std::abs(z[0].get<double>() - ln.x[i]) < 1e-9 &&
                            std::abs(std::abs(z[1].get<double>()) - std::abs(ln.y[i])) < 1e-9);
        EXPECT_TRUE(found) << ln.x[i] << " " << ln.y[i];
      }
  EXPECT_NE(f.title.find("flexible and rigid"), std::string::npos) << f.title;
  expect_png_of_size(f, 400, 260);
}

TEST(FlexibleWingPlots, PassivePitchFlexibleAndRigidSchedule) {
  const render::Figure f = run_figure(flexible(), "passive_pitch", small_plot());
  ASSERT_EQ(f.lines.size(), 2u);
  EXPECT_NE(f.lines[0].label.find("flexible"), std::string::npos);
  EXPECT_NE(f.lines[1].label.find("rigid"), std::string::npos);
  EXPECT_TRUE(f.lines[1].dashed);
  // the rigid schedule is the flexible wing's pitch: the two curves coincide
  ASSERT_EQ(f.lines[0].y.size(), f.lines[1].y.size());
  for (std::size_t i = 0; i < f.lines[0].y.size(); ++i)
    ASSERT_NEAR(f.lines[0].y[i], f.lines[1].y[i], 1e-6);
  EXPECT_NE(f.y.label.find("deg"), std::string::npos) << f.y.label;
  EXPECT_FALSE(f.bands.empty()); // the forward half stroke shaded
  expect_png_of_size(f, 400, 260);
  PlotOptions o = small_plot();
  o.cycles = 2;
  EXPECT_DOUBLE_EQ(run_figure(flexible(), "passive_pitch", o).x.max.value_or(0), 2);
  o = small_plot();
  o.quantities = {"X_N"};
  EXPECT_EQ(error_pointer([&] { run_figure(flexible(), "passive_pitch", o); }), "/quantities");
}

TEST(FlexibleWingPlots, DeformedChordsInHoverAndPerturbed) {
  const render::Figure f = run_figure(flexible(), "deformed_chord", small_plot());
  EXPECT_TRUE(f.equal_aspect);
  EXPECT_NE(f.x.label.find("mm"), std::string::npos);
  EXPECT_NE(f.y.label.find("mm"), std::string::npos);
  // hover and perturbed chords (one polyline each, chords separated by NaN) and their leading
  // edges (markers)
  ASSERT_EQ(f.lines.size(), 4u);
  EXPECT_NE(f.lines[0].label.find("hover"), std::string::npos);
  EXPECT_NE(f.lines[2].label.find("forward velocity"), std::string::npos);
  EXPECT_NE(f.lines[0].color, f.lines[2].color);
  for (const std::size_t i : {0u, 2u}) {
    const auto &y = f.lines[i].y;
    EXPECT_EQ(std::count_if(y.begin(), y.end(), [](double v) { return std::isnan(v); }), 7);
    EXPECT_EQ(f.lines[i].x.size(), 8u * 9u + 7u); // 8 chords of 9 nodes
    EXPECT_EQ(f.lines[i + 1].x.size(), 8u);
    EXPECT_FALSE(f.lines[i + 1].draw_line);
  }
  // millimetres: the stroke spans about 2 r2 Z = 3.3 mm
  const auto [lo, hi] = std::minmax_element(f.lines[1].x.begin(), f.lines[1].x.end());
  EXPECT_NEAR(*hi - *lo, 2 * 1.31 * 72 * M_PI / 180, 0.5);
  EXPECT_EQ(f.annotations.size(), 2u); // the two half strokes' rows
  expect_png_of_size(f, 400, 260);
  PlotOptions o = small_plot();
  o.quantities = {"X_N"};
  EXPECT_EQ(error_pointer([&] { run_figure(flexible(), "deformed_chord", o); }), "/quantities");
}

TEST(FlexibleWingPlots, DocumentsWithoutTheirDataSayWhere) {
  Json doc = flexible();
  doc["analysis"]["wings"]["flexible"]["chords"]["hover"] = Json::array();
  doc["analysis"]["wings"]["rigid"]["chords"]["hover"] = Json::array();
  EXPECT_EQ(plot_names(doc), (std::vector<std::string>{"eigenvalues", "passive_pitch"}));
  EXPECT_EQ(error_pointer([&] { run_figure(doc, "deformed_chord", small_plot()); }),
            "/analysis/wings/flexible/chords/hover");
  doc = flexible();
  doc["analysis"]["wings"]["flexible"]["chords"]["hover"][0]["y_m"] = Json::array({1.0});
  EXPECT_EQ(error_pointer([&] { run_figure(doc, "deformed_chord", small_plot()); }),
            "/analysis/wings/flexible/chords/hover/0");
  doc = flexible();
  for (const char *w : {"flexible", "rigid"})
    doc["analysis"]["wings"][w].erase("modes");
  EXPECT_EQ(error_pointer([&] { run_figure(doc, "eigenvalues", small_plot()); }),
            "/analysis/wings/flexible/modes");
  doc = flexible();
  doc.erase("time_series");
  EXPECT_EQ(error_pointer([&] { run_figure(doc, "passive_pitch", small_plot()); }),
            "/time_series/columns/passive_pitch_deg");
  // the quasi-steady and CFD plots are not these
  EXPECT_EQ(error_pointer([&] { run_figure(flexible(), "forces", small_plot()); }), "/name");
  EXPECT_EQ(error_pointer([&] { run_figure(flexible(), "vorticity", small_plot()); }), "/name");
}

} // namespace
} // namespace wb::report::flexible_wing_plots_test

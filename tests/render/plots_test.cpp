// The plot kinds as Figures (render/plots.hpp): axes, units, legends and data layout; the
// pixels of the same plots are compared with reference images in reference_images_test.cpp.
#include "render/plots.hpp"
#include "support/common.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace wb::render {
namespace {

using wbtest::kMicro;

std::vector<double> samples(int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i)
    t.push_back(double(i) / n);
  return t;
}

std::vector<double> wave(const std::vector<double> &t, double amplitude, double phase = 0) {
  std::vector<double> y;
  for (double s : t)
    y.push_back(amplitude * std::sin(2 * M_PI * s + phase));
  return y;
}

CyclePlot force_cycle(int cycles = 1) {
  CyclePlot p;
  p.title = "Aerodynamic forces";
  p.quantity = "force";
  p.unit = "N";
  p.t_over_T = samples(16);
  p.curves.push_back({"vertical", wave(p.t_over_T, 1.2e-3), false, false, ""});
  p.curves.push_back({"right wing", wave(p.t_over_T, 0.6e-3, 1), true, false, ""});
  p.downstroke = {{0.0, 0.45}, {0.9, 1.0}};
  p.cycles = cycles;
  p.width_px = 400;
  p.height_px = 260;
  p.footnote = "test";
  return p;
}

TEST(CyclePlot, AxesTitleAndUnits) {
  const Figure f = cycle_plot(force_cycle());
  EXPECT_EQ(f.title, "Aerodynamic forces");
  EXPECT_EQ(f.footnote, "test");
  EXPECT_EQ(f.width_px, 400);
  EXPECT_EQ(f.height_px, 260);
  EXPECT_EQ(f.x.label, "time (t/T)");
  EXPECT_EQ(f.y.label, "force (mN)"); // 1.2e-3 N
  ASSERT_TRUE(f.x.min && f.x.max);
  EXPECT_EQ(*f.x.min, 0);
  EXPECT_EQ(*f.x.max, 1);
  EXPECT_TRUE(f.zero_lines);
}

TEST(CyclePlot, ValuesAreScaledToTheUnit) {
  const CyclePlot p = force_cycle();
  const Figure f = cycle_plot(p);
  ASSERT_EQ(f.lines.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t i = 0; i < p.t_over_T.size(); ++i)
      EXPECT_NEAR(f.lines[k].y[i], 1e3 * p.curves[k].y[i], 1e-12);
  CyclePlot small = p;
  for (auto &c : small.curves)
    for (double &v : c.y)
      v *= 0.1; // 120 uN
  EXPECT_EQ(cycle_plot(small).y.label, "force (" + kMicro + "N)");
  CyclePlot angles = p;
  angles.quantity = "angle";
  angles.unit = "deg";
  const Figure fa = cycle_plot(angles);
  EXPECT_EQ(fa.y.label, "angle (deg)");
  EXPECT_DOUBLE_EQ(fa.lines[0].y[4], p.curves[0].y[4]);
  CyclePlot none = p;
  none.unit.clear();
  EXPECT_EQ(cycle_plot(none).y.label, "force");
}

TEST(CyclePlot, LinesRepeatOverCyclesAndClose) {
  const CyclePlot p = force_cycle(3);
  const Figure f = cycle_plot(p);
  ASSERT_TRUE(f.x.max);
  EXPECT_EQ(*f.x.max, 3);
  for (const Line &ln : f.lines) {
    ASSERT_EQ(ln.x.size(), 3 * p.t_over_T.size() + 1);
    ASSERT_EQ(ln.y.size(), ln.x.size());
    EXPECT_DOUBLE_EQ(ln.x.front(), 0);
    EXPECT_DOUBLE_EQ(ln.x.back(), 3); // closed at t/T = cycles
    EXPECT_DOUBLE_EQ(ln.y.back(), ln.y.front());
    for (std::size_t i = 1; i < ln.x.size(); ++i)
      EXPECT_GT(ln.x[i], ln.x[i - 1]);
    for (std::size_t i = 0; i < p.t_over_T.size(); ++i) // periodic
      EXPECT_DOUBLE_EQ(ln.y[i], ln.y[i + 2 * p.t_over_T.size()]);
  }
}

TEST(CyclePlot, SeriesColoursDashesAndLegend) {
  const Figure f = cycle_plot(force_cycle());
  EXPECT_EQ(f.lines[0].color, series_color(0));
  EXPECT_EQ(f.lines[1].color, series_color(1));
  EXPECT_FALSE(f.lines[0].dashed);
  EXPECT_TRUE(f.lines[1].dashed);
  EXPECT_EQ(f.lines[0].label, "vertical");
  EXPECT_EQ(f.lines[1].label, "right wing");
}

TEST(CyclePlot, DownstrokeBandsInEveryCycle) {
  const Figure f = cycle_plot(force_cycle(2));
  ASSERT_EQ(f.bands.size(), 4u);
  EXPECT_EQ(f.band_label, "downstroke");
  EXPECT_DOUBLE_EQ(f.bands[0].x0, 0.0);
  EXPECT_DOUBLE_EQ(f.bands[0].x1, 0.45);
  EXPECT_DOUBLE_EQ(f.bands[1].x0, 0.9);
  EXPECT_DOUBLE_EQ(f.bands[2].x0, 1.0);
  EXPECT_DOUBLE_EQ(f.bands[3].x1, 2.0);
  CyclePlot none = force_cycle();
  none.downstroke.clear();
  EXPECT_TRUE(cycle_plot(none).bands.empty());
  EXPECT_TRUE(cycle_plot(none).band_label.empty());
}

TEST(CyclePlot, NegativeShadingPassesThrough) {
  CyclePlot p = force_cycle();
  p.curves[0].shade_negative = true;
  p.curves[0].negative_label = "negative total power (elastic storage)";
  const Figure f = cycle_plot(p);
  EXPECT_TRUE(f.lines[0].shade_negative);
  EXPECT_EQ(f.lines[0].negative_label, "negative total power (elastic storage)");
  EXPECT_FALSE(f.lines[1].shade_negative);
}

TEST(CyclePlot, ZeroCyclesIsOneAndShortCurvesAreCut) {
  CyclePlot p = force_cycle(0);
  p.curves[1].y.resize(5);
  p.curves.push_back({"empty", {}, false, false, ""});
  const Figure f = cycle_plot(p);
  ASSERT_TRUE(f.x.max);
  EXPECT_EQ(*f.x.max, 1);
  EXPECT_EQ(f.lines[0].x.size(), 17u);
  EXPECT_EQ(f.lines[1].x.size(), 6u);
  EXPECT_TRUE(f.lines[2].x.empty());
}

SweepPlot frequency_sweep() {
  SweepPlot p;
  p.title = "vertical force mean over the sweep";
  p.x_label = "/kinematics/frequency_hz (Hz)";
  p.quantity = "vertical force mean";
  p.unit = "N";
  p.integer_x = true;
  p.groups.push_back({"blades = 5", {200, 100, 150}, {4e-4, 1e-4, 2.25e-4}});
  p.groups.push_back({"blades = 10", {100, 150, 200}, {1.1e-4, 2.4e-4, 4.3e-4}});
  return p;
}

TEST(SweepPlot, OneLinePerGroupSortedByX) {
  const Figure f = sweep_plot(frequency_sweep());
  ASSERT_EQ(f.lines.size(), 2u);
  EXPECT_EQ(f.lines[0].x, (std::vector<double>{100, 150, 200}));
  EXPECT_NEAR(f.lines[0].y[0], 100, 1e-9); // uN
  EXPECT_NEAR(f.lines[0].y[2], 400, 1e-9);
  EXPECT_EQ(f.lines[0].label, "blades = 5");
  EXPECT_EQ(f.lines[1].label, "blades = 10");
  EXPECT_EQ(f.y.label, "vertical force mean (" + kMicro + "N)");
  EXPECT_EQ(f.x.label, "/kinematics/frequency_hz (Hz)");
  EXPECT_TRUE(f.x.integer_ticks);
}

TEST(SweepPlot, MarkersAndColoursDiffer) {
  SweepPlot p = frequency_sweep();
  for (int k = 0; k < 3; ++k)
    p.groups.push_back(p.groups[0]);
  const Figure f = sweep_plot(p);
  ASSERT_EQ(f.lines.size(), 5u);
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    EXPECT_NE(f.lines[i].marker, Marker::kNone);
    EXPECT_EQ(f.lines[i].color, series_color(i));
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_NE(f.lines[i].marker, f.lines[j].marker) << i << " " << j;
  }
}

TEST(SweepPlot, MismatchedLengthsUseTheShorter) {
  SweepPlot p = frequency_sweep();
  p.groups[0].y.pop_back();
  const Figure f = sweep_plot(p);
  EXPECT_EQ(f.lines[0].x.size(), 2u);
  EXPECT_EQ(f.lines[0].y.size(), 2u);
}

EigenPlot modes() {
  EigenPlot p;
  p.title = "Eigenvalues of the longitudinal dynamics";
  p.values = {{-2, 8}, {-2, -8}, {-5, 0}, {1.5, 0}};
  p.labels = {"", "", "heave", "pitch"};
  std::vector<std::complex<double>> locus;
  for (int i = 0; i <= 10; ++i)
    locus.emplace_back(-6 + 0.8 * i, 3 * std::sin(0.3 * i));
  p.loci.push_back({"forward speed 0..5 m/s", locus});
  return p;
}

TEST(EigenPlot, StableHalfPlaneAxesAndLabels) {
  const Figure f = eigen_plot(modes());
  EXPECT_EQ(f.x.label, "Re(\xCE\xBB) (1/s)");
  EXPECT_EQ(f.y.label, "Im(\xCE\xBB) (1/s)");
  EXPECT_TRUE(f.zero_lines);
  ASSERT_EQ(f.regions.size(), 1u);
  EXPECT_TRUE(std::isinf(f.regions[0].x0) && f.regions[0].x0 < 0);
  EXPECT_EQ(f.regions[0].x1, 0);
  EXPECT_TRUE(std::isinf(f.regions[0].y0) && std::isinf(f.regions[0].y1));
  EXPECT_LT(f.regions[0].color.a, 80); // a tint
  EXPECT_NE(f.region_label.find("stable"), std::string::npos);
  ASSERT_EQ(f.annotations.size(), 2u);
  EXPECT_EQ(f.annotations[0].text, "heave");
  EXPECT_EQ(f.annotations[1].x, 1.5);
}

TEST(EigenPlot, EigenvaluesAreCrossesAndLociLines) {
  const Figure f = eigen_plot(modes());
  ASSERT_EQ(f.lines.size(), 2u);
  const Line &locus = f.lines[0], &pts = f.lines.back();
  EXPECT_EQ(locus.label, "forward speed 0..5 m/s");
  EXPECT_EQ(locus.x.size(), 11u);
  EXPECT_TRUE(locus.draw_line);
  EXPECT_FALSE(pts.draw_line);
  EXPECT_EQ(pts.marker, Marker::kCross);
  EXPECT_EQ(pts.x, (std::vector<double>{-2, -2, -5, 1.5}));
  EXPECT_EQ(pts.y, (std::vector<double>{8, -8, 0, 0}));
  EXPECT_NE(locus.color, pts.color);
  EigenPlot unit = modes();
  unit.unit = "1/T";
  EXPECT_EQ(eigen_plot(unit).x.label, "Re(\xCE\xBB) (1/T)");
}

MapPlot vortex_map(bool equal_aspect) {
  MapPlot p;
  p.title = "Vorticity";
  p.x_label = "x (mm)";
  p.y_label = "z (mm)";
  p.equal_aspect = equal_aspect;
  p.field.nx = 3;
  p.field.ny = 2;
  p.field.x0 = -1;
  p.field.x1 = 3;
  p.field.y0 = 0;
  p.field.y1 = 1;
  p.field.values = {1, 2, 3, 4, 5, 6};
  p.field.colorbar_label = "vorticity (1/s)";
  return p;
}

TEST(MapPlot, AxesFollowTheField) {
  const Figure f = map_plot(vortex_map(false));
  ASSERT_TRUE(f.field);
  EXPECT_EQ(f.field->values.size(), 6u);
  EXPECT_EQ(f.field->colorbar_label, "vorticity (1/s)");
  ASSERT_TRUE(f.x.min && f.x.max && f.y.min && f.y.max);
  EXPECT_EQ(*f.x.min, -1);
  EXPECT_EQ(*f.x.max, 3);
  EXPECT_EQ(*f.y.min, 0);
  EXPECT_EQ(*f.y.max, 1);
  EXPECT_EQ(f.x.label, "x (mm)");
  EXPECT_EQ(f.y.label, "z (mm)");
  EXPECT_TRUE(f.lines.empty());
}

TEST(MapPlot, EqualAspectLeavesTheRangesToTheRenderer) {
  const Figure f = map_plot(vortex_map(true));
  EXPECT_TRUE(f.equal_aspect);
  EXPECT_FALSE(f.x.min || f.x.max || f.y.min || f.y.max);
}

StrokePlot figure_eight() {
  StrokePlot p;
  p.title = "Stroke diagram";
  for (int i = 0; i < 40; ++i) {
    const double t = i / 40.0;
    p.tip_x.push_back(8 * std::cos(2 * M_PI * t));
    p.tip_y.push_back(std::sin(4 * M_PI * t));
  }
  for (int i = 0; i < 6; ++i) {
    p.le_x.push_back(i);
    p.le_y.push_back(0);
    p.te_x.push_back(i - 0.5);
    p.te_y.push_back(-1);
    p.chord_downstroke.push_back(i < 4);
  }
  p.upstroke_note = " (drawn 1.6 chords lower)";
  return p;
}

TEST(StrokePlot, EqualAspectClosedTipPathAndChords) {
  const Figure f = stroke_plot(figure_eight());
  EXPECT_TRUE(f.equal_aspect);
  EXPECT_EQ(f.x.label, "position along the stroke plane (mm)");
  EXPECT_EQ(f.y.label, "deviation from the stroke plane (mm)");
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_EQ(f.lines[0].x.size(), 41u);
  EXPECT_EQ(f.lines[0].x.back(), f.lines[0].x.front());
  EXPECT_EQ(f.lines[0].y.back(), f.lines[0].y.front());
  EXPECT_TRUE(f.lines[0].dashed);
  ASSERT_EQ(f.segments.size(), 2u);
  EXPECT_EQ(f.segments[0].x0.size(), 4u); // downstroke
  EXPECT_EQ(f.segments[1].x0.size(), 2u);
  EXPECT_EQ(f.segments[1].x0[0], 4);
  EXPECT_EQ(f.segments[1].y1[0], -1);
  EXPECT_TRUE(f.segments[0].dot_at_start);
  EXPECT_NE(f.segments[0].color, f.segments[1].color);
  EXPECT_NE(f.segments[0].label.find("downstroke"), std::string::npos);
  EXPECT_EQ(f.segments[1].label, "chord, upstroke (drawn 1.6 chords lower)");
}

TEST(StrokePlot, LengthUnitAndMissingFlags) {
  StrokePlot p = figure_eight();
  p.length_unit = "m";
  p.chord_downstroke.resize(2); // chords without a flag count as upstroke
  const Figure f = stroke_plot(p);
  EXPECT_EQ(f.x.label, "position along the stroke plane (m)");
  EXPECT_EQ(f.segments[0].x0.size(), 2u);
  EXPECT_EQ(f.segments[1].x0.size(), 4u);
  StrokePlot empty;
  EXPECT_TRUE(stroke_plot(empty).lines[0].x.empty());
}

} // namespace
} // namespace wb::render

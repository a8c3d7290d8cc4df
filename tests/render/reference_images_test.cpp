// Reference images: one small deterministic figure of each plot kind, built from analytic
// data, compared with tests/data/render/<kind>.png within a tolerance (FreeType, Mesa and
// libpng versions may move a few anti-aliased pixels). On a mismatch the actual image and a
// difference image are written to render_actual/ next to the test executable.
//
// Regenerate the references (after an intended change of the plots), then look at them:
//   WB_UPDATE_RENDER_REFERENCES=1 build/<dir>/tests/test_render --gtest_filter='Reference*'
#include "image_probe.hpp"
#include "render/plots.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <gtest/gtest.h>

namespace wb::render {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 400, kHeight = 260;
constexpr double kMaxMeanAbs = 1.0;        // mean absolute difference per channel
constexpr double kMaxFractionOver = 0.005; // of pixels differing by more than 48 in a channel

fs::path reference_path(const std::string &kind) {
  return fs::path(WB_TEST_DATA_DIR) / "render" / (kind + ".png");
}

fs::path actual_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::current_path() : exe.parent_path()) / "render_actual";
}

bool updating() {
  const char *v = std::getenv("WB_UPDATE_RENDER_REFERENCES");
  return v && std::string(v) == "1";
}

// |a - b| per pixel, amplified, on white: where the images differ
Image difference_image(const Image &a, const Image &b) {
  Image d = a;
  for (std::size_t i = 0; i < d.rgba.size(); i += 4) {
    int m = 0;
    for (std::size_t c = 0; c < 3; ++c)
      m = std::max(m, std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])));
    const auto v = std::uint8_t(255 - std::min(255, 4 * m));
    d.rgba[i] = 255;
    d.rgba[i + 1] = v;
    d.rgba[i + 2] = v;
    d.rgba[i + 3] = 255;
  }
  return d;
}

void check_against_reference(const std::string &kind, const Figure &fig) {
  const std::string png = render_png(fig);
  const fs::path ref = reference_path(kind);
  if (updating()) {
    probe::write_file(ref, png);
    std::cout << "[ updated  ] " << ref.string() << " (" << png.size() << " bytes)\n";
    return;
  }
  ASSERT_TRUE(fs::exists(ref)) << ref << " is missing; generate it with "
                               << "WB_UPDATE_RENDER_REFERENCES=1";
  EXPECT_LT(png.size(), 60u * 1024u) << "keep the reference images small";
  const Image actual = probe::from_png(png), expected = probe::from_png(probe::read_file(ref));
  const probe::Comparison c = probe::compare(actual, expected);
  const bool ok = c.same_size && c.mean_abs < kMaxMeanAbs && c.fraction_over < kMaxFractionOver;
  if (!ok) {
    const fs::path dir = actual_dir();
    probe::write_file(dir / (kind + ".png"), png);
    if (c.same_size)
      probe::write_file(dir / (kind + "_diff.png"),
                        probe::to_png(difference_image(actual, expected)));
    ADD_FAILURE() << kind << ": differs from " << ref.string() << "\n  size " << actual.width << "x"
                  << actual.height << " vs " << expected.width << "x" << expected.height
                  << "\n  mean absolute channel difference " << c.mean_abs << " (limit "
                  << kMaxMeanAbs
                  << ")\n  pixels differing by more than 48: " << 100 * c.fraction_over
                  << " % (limit " << 100 * kMaxFractionOver << " %)\n  largest channel difference "
                  << c.max_channel << "\n  actual image and difference: " << (dir / kind).string()
                  << "{.png,_diff.png}";
  }
}

std::vector<double> cycle_samples(int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i)
    t.push_back(double(i) / n);
  return t;
}

Figure cycle_reference() {
  // power of a flapping wing: aerodynamic always positive, inertial alternating, total shaded
  // where it is negative
  CyclePlot p;
  p.title = "Power";
  p.quantity = "power";
  p.unit = "W";
  p.t_over_T = cycle_samples(64);
  Curve aero{"aerodynamic", {}, false, false, ""}, inertial{"inertial", {}, true, false, ""},
      total{"total", {}, false, true, "negative total power"};
  for (double t : p.t_over_T) {
    const double a = 1.2e-3 * std::pow(std::sin(2 * M_PI * t), 2);
    const double i = 1.6e-3 * std::sin(4 * M_PI * t + 0.6);
    aero.y.push_back(a);
    inertial.y.push_back(i);
    total.y.push_back(a + i);
  }
  p.curves = {aero, inertial, total};
  p.downstroke = {{0.0, 0.5}};
  p.cycles = 2;
  p.footnote = "reference \xC2\xB7 cycle";
  p.width_px = kWidth;
  p.height_px = kHeight;
  return cycle_plot(p);
}

Figure sweep_reference() {
  SweepPlot p;
  p.title = "vertical force mean over the sweep";
  p.x_label = "/kinematics/frequency_hz (Hz)";
  p.quantity = "vertical force mean";
  p.unit = "N";
  p.integer_x = true;
  for (int blades : {5, 10, 20}) {
    SweepGroup g;
    g.label = "/simulation/blades = " + std::to_string(blades);
    for (double f : {100.0, 125.0, 150.0, 175.0, 200.0}) {
      g.x.push_back(f);
      g.y.push_back(1.5e-8 * f * f * (1 + 0.02 * blades));
    }
    p.groups.push_back(g);
  }
  p.footnote = "reference \xC2\xB7 sweep";
  p.width_px = kWidth;
  p.height_px = kHeight;
  return sweep_plot(p);
}

Figure eigen_reference() {
  EigenPlot p;
  p.title = "Eigenvalues";
  p.values = {{-2, 8}, {-2, -8}, {-6, 0}, {1.5, 0}};
  p.labels = {"oscillatory", "", "heave", "pitch"};
  std::vector<std::complex<double>> locus;
  for (int i = 0; i <= 12; ++i)
    locus.emplace_back(-7 + 0.7 * i, 5 * std::sin(M_PI * i / 12));
  p.loci.push_back({"speed 0..3 m/s", locus});
  p.footnote = "reference \xC2\xB7 eigen";
  p.width_px = kWidth;
  p.height_px = kHeight;
  return eigen_plot(p);
}

Figure map_reference() {
  // a vortex dipole beside a round body: vorticity, velocity arrows, masked body
  MapPlot p;
  p.title = "Vorticity";
  p.x_label = "x (mm)";
  p.y_label = "z (mm)";
  p.equal_aspect = true;
  Field &f = p.field;
  f.nx = 61;
  f.ny = 41;
  f.x0 = -3;
  f.x1 = 3;
  f.y0 = -2;
  f.y1 = 2;
  f.map = Colormap::kDiverging;
  f.levels = 12;
  f.colorbar_label = "vorticity (1/s)";
  f.arrow_stride = 6;
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const double x = f.x0 + (f.x1 - f.x0) * i / (f.nx - 1);
      const double y = f.y0 + (f.y1 - f.y0) * j / (f.ny - 1);
      const double a = std::exp(-((x - 1) * (x - 1) + (y - 0.6) * (y - 0.6)) * 1.5);
      const double b = std::exp(-((x - 1) * (x - 1) + (y + 0.6) * (y + 0.6)) * 1.5);
      f.values.push_back(40 * (a - b));
      f.u.push_back(-(y - 0.6) * a + (y + 0.6) * b);
      f.v.push_back((x - 1) * a - (x - 1) * b);
      f.mask.push_back((x + 1.5) * (x + 1.5) + y * y < 0.49 ? 1 : 0);
    }
  p.footnote = "reference \xC2\xB7 map";
  p.width_px = kWidth;
  p.height_px = kHeight;
  return map_plot(p);
}

Figure stroke_reference() {
  StrokePlot p;
  p.title = "Stroke diagram";
  const int n = 48;
  std::vector<double> phi, theta, eta;
  for (int i = 0; i < n; ++i) {
    const double t = double(i) / n;
    phi.push_back(-60 * std::cos(2 * M_PI * t)); // deg, rising in the first half: downstroke
    theta.push_back(8 * std::sin(4 * M_PI * t));
    eta.push_back(90 - 50 * std::tanh(4 * std::sin(2 * M_PI * t))); // 40 down, 140 up
  }
  const double R = 8.4, r2 = 0.55 * R, chord = 2.9, axis = 0.29;
  for (int i = 0; i < n; ++i) {
    p.tip_x.push_back(R * phi[std::size_t(i)] * M_PI / 180);
    p.tip_y.push_back(R * theta[std::size_t(i)] * M_PI / 180);
  }
  for (int i = 0; i < n; i += 4) {
    const std::size_t k = std::size_t(i);
    const bool down = i < n / 2;
    const double x = r2 * phi[k] * M_PI / 180, y = r2 * theta[k] * M_PI / 180 - (down ? 0 : 4.6);
    const double e = eta[k] * M_PI / 180;
    p.le_x.push_back(x + axis * chord * std::cos(e));
    p.le_y.push_back(y + axis * chord * std::sin(e));
    p.te_x.push_back(x - (1 - axis) * chord * std::cos(e));
    p.te_y.push_back(y - (1 - axis) * chord * std::sin(e));
    p.chord_downstroke.push_back(down);
  }
  p.upstroke_note = " (drawn 1.6 chords lower)";
  p.footnote = "reference \xC2\xB7 stroke";
  p.width_px = kWidth;
  p.height_px = kHeight;
  return stroke_plot(p);
}

TEST(ReferenceImage, Cycle) { check_against_reference("cycle", cycle_reference()); }
TEST(ReferenceImage, Sweep) { check_against_reference("sweep", sweep_reference()); }
TEST(ReferenceImage, Eigen) { check_against_reference("eigen", eigen_reference()); }
TEST(ReferenceImage, Map) { check_against_reference("map", map_reference()); }
TEST(ReferenceImage, Stroke) { check_against_reference("stroke", stroke_reference()); }

TEST(ReferenceImage, ComparisonDetectsAChange) {
  // the tolerance is not so loose that a changed plot passes: a different title and a
  // missing curve both exceed it
  const Image base = render_image(cycle_reference());
  Figure retitled = cycle_reference();
  retitled.title = "Aerodynamic power of both wings";
  Figure fewer = cycle_reference();
  fewer.lines.pop_back();
  for (const Figure *f : {&retitled, &fewer}) {
    const probe::Comparison c = probe::compare(base, render_image(*f));
    ASSERT_TRUE(c.same_size);
    EXPECT_TRUE(c.mean_abs >= kMaxMeanAbs || c.fraction_over >= kMaxFractionOver)
        << "mean " << c.mean_abs << ", over " << c.fraction_over;
  }
  const probe::Comparison same = probe::compare(base, render_image(cycle_reference()));
  EXPECT_EQ(same.max_channel, 0);
}

} // namespace
} // namespace wb::render

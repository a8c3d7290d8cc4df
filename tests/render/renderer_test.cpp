// Drawing Figures off-screen (render/renderer.hpp): determinism, sizes, and that the parts of
// a plot (frame, text, lines, bands, shading, fields, regions) reach the pixels.
#include "render/renderer.hpp"

#include "core/error.hpp"
#include "image_probe.hpp"
#include "render/png.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <thread>

namespace wb::render {
namespace {

using probe::at;
using probe::count;
using probe::count_near;
using probe::find_frame;
using probe::Rect;

constexpr double kInf = std::numeric_limits<double>::infinity();
// the first series colour, also its anti-aliased edges (the grid and text are neutral)
bool bluish(Rgba c) { return c.b > c.r + 50; }
const Rgba kMaskGrey{150, 150, 150, 255};
const Rgba kZeroLine{120, 120, 120, 255};

Line sine(std::size_t colour, double amplitude = 1, int n = 65) {
  Line ln;
  ln.color = series_color(colour);
  for (int i = 0; i < n; ++i) {
    const double t = double(i) / (n - 1);
    ln.x.push_back(t);
    ln.y.push_back(amplitude * std::sin(2 * M_PI * t));
  }
  return ln;
}

Figure basic(int w = 320, int h = 200) {
  Figure fig;
  fig.width_px = w;
  fig.height_px = h;
  fig.x.label = "time (t/T)";
  fig.y.label = "force (mN)";
  fig.lines.push_back(sine(0));
  fig.lines.back().label = "vertical";
  return fig;
}

// a diverging field v = x - 1 over [0, 2] x [0, 1], with a masked block around (1.5, 0.5)
Figure field_figure(bool with_mask) {
  Figure fig;
  fig.width_px = 320;
  fig.height_px = 200;
  Field f;
  f.nx = 21;
  f.ny = 21;
  f.x0 = 0;
  f.x1 = 2;
  f.y0 = 0;
  f.y1 = 1;
  f.map = Colormap::kDiverging;
  f.colorbar_label = "value (1/s)";
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      f.values.push_back(0.1 * i - 1);
      if (with_mask)
        f.mask.push_back(i >= 13 && i <= 17 && j >= 8 && j <= 12 ? 1 : 0);
    }
  fig.x.min = f.x0;
  fig.x.max = f.x1;
  fig.y.min = f.y0;
  fig.y.max = f.y1;
  fig.field = f;
  return fig;
}

void expect_invalid_input(const Figure &fig, const char *what) {
  try {
    render_image(fig);
    ADD_FAILURE() << what << ": no exception";
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput) << what << ": " << e.what();
  }
}

int differing_pixels(const Image &a, const Image &b, Rect r) {
  int n = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      n += at(a, x, y) == at(b, x, y) ? 0 : 1;
  return n;
}

TEST(Render, SameFigureGivesTheSameBytes) {
  const Figure fig = basic();
  const std::string a = render_png(fig), b = render_png(fig);
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(render_image(fig).rgba == render_image(fig).rgba);
  // a different figure in between leaves no trace
  Figure other = basic(500, 300);
  other.title = "something else";
  render_png(other);
  EXPECT_TRUE(render_png(fig) == a);
}

TEST(Render, SameBytesOnOtherThreads) {
  const Figure fig = basic();
  const std::string here = render_png(fig);
  std::string there, concurrent_a, concurrent_b;
  std::thread([&] { there = render_png(fig); }).join();
  EXPECT_TRUE(there == here);
  // two threads at once, each with its own context
  std::thread ta([&] { concurrent_a = render_png(fig); });
  std::thread tb([&] { concurrent_b = render_png(fig); });
  ta.join();
  tb.join();
  EXPECT_TRUE(concurrent_a == here);
  EXPECT_TRUE(concurrent_b == here);
}

TEST(Render, ReusedLargerBufferGivesTheSameBytes) {
  // this thread's buffer grows for a large plot and is reused for a small one; a fresh thread
  // renders the small one into a buffer of exactly its size
  render_png(basic(900, 700));
  const std::string reused = render_png(basic());
  std::string fresh;
  std::thread([&] { fresh = render_png(basic()); }).join();
  EXPECT_TRUE(reused == fresh);
}

TEST(Render, ImageSizeIsTheRequestedSize) {
  for (auto [w, h] :
       {std::pair{320, 200}, std::pair{333, 217}, std::pair{16, 16}, std::pair{200, 700}}) {
    const Image img = render_image(basic(w, h));
    EXPECT_EQ(img.width, w);
    EXPECT_EQ(img.height, h);
    ASSERT_EQ(img.rgba.size(), std::size_t(w) * std::size_t(h) * 4);
    const DecodedPng d = decode_png(render_png(basic(w, h)));
    ASSERT_EQ(d.width, w);
    ASSERT_EQ(d.height, h);
    // the PNG has the same colours (it is RGB)
    int differing = 0;
    for (std::size_t i = 0; i < img.rgba.size(); ++i)
      differing += i % 4 != 3 && std::uint8_t(d.rgba[i]) != img.rgba[i] ? 1 : 0;
    EXPECT_EQ(differing, 0) << w << "x" << h;
  }
}

TEST(Render, WhiteBackground) {
  const Image img = render_image(basic());
  EXPECT_TRUE(probe::is_white(at(img, 0, 0)));
  EXPECT_TRUE(probe::is_white(at(img, img.width - 1, img.height - 1)));
  EXPECT_GT(count(img, probe::whole(img), probe::is_white), img.width * img.height / 2);
}

// Regression (found by this suite): blending with
// GL_SRC_ALPHA / GL_ONE_MINUS_SRC_ALPHA also blends the destination alpha, so render_image
// returns translucent pixels wherever an anti-aliased or translucent primitive was drawn
// (lines, bands, shading). The plot is opaque (png.hpp); the Image should be too.
TEST(Render, ImageIsOpaque) {
  Figure fig = basic();
  fig.bands.push_back({0.1, 0.4});
  const Image img = render_image(fig);
  const int translucent = count(img, probe::whole(img), [](Rgba c) { return c.a != 255; });
  EXPECT_EQ(translucent, 0) << "of " << img.width * img.height << " pixels";
}

TEST(Render, FrameAndTicksArePresent) {
  const Image img = render_image(basic());
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  // margins for tick labels and axis labels on the left and below, the legend on the right
  EXPECT_GT(f.left, 20);
  EXPECT_GT(f.top, 2);
  EXPECT_LT(f.bottom, img.height - 20);
  EXPECT_LT(f.right, img.width - 40);
  EXPECT_GT(f.width(), img.width / 3);
  EXPECT_GT(f.height(), img.height / 2);
  // the four sides are solid (GL may leave out a corner pixel of the loop)
  for (int x = f.left + 1; x < f.right; ++x) {
    ASSERT_EQ(at(img, x, f.top), probe::kInk) << x;
    ASSERT_EQ(at(img, x, f.bottom), probe::kInk) << x;
  }
  for (int y = f.top + 1; y < f.bottom; ++y) {
    ASSERT_EQ(at(img, f.left, y), probe::kInk) << y;
    ASSERT_EQ(at(img, f.right, y), probe::kInk) << y;
  }
  // tick marks just outside the bottom and left sides
  EXPECT_GE(count_near(img, {f.left, f.bottom + 2, f.right + 1, f.bottom + 3}, probe::kInk, 0), 3);
  EXPECT_GE(count_near(img, {f.left - 3, f.top, f.left - 2, f.bottom + 1}, probe::kInk, 0), 3);
  // tick labels and the axis labels: dark pixels below the ticks and left of them
  EXPECT_GT(count(img, {f.left, f.bottom + 4, f.right, img.height}, probe::is_dark), 30);
  EXPECT_GT(count(img, {0, f.top, f.left - 4, f.bottom}, probe::is_dark), 30);
}

TEST(Render, TitleIsDrawnInTheTitleBand) {
  Figure with = basic(), without = basic();
  with.title = "Aerodynamic forces";
  const Image a = render_image(with), b = render_image(without);
  const probe::Frame fa = find_frame(a), fb = find_frame(b);
  ASSERT_TRUE(fa.found);
  ASSERT_TRUE(fb.found);
  EXPECT_GT(fa.top, fb.top + 5); // the title pushes the plot down
  const Rect band{a.width / 4, 0, 3 * a.width / 4, fa.top - 1};
  EXPECT_GT(count(a, band, probe::is_dark), 20);
  EXPECT_EQ(count(b, {band.x0, 0, band.x1, fb.top - 1}, probe::is_dark), 0);
  EXPECT_GT(differing_pixels(a, b, band), 40);
  // centred
  int lo = a.width, hi = 0;
  for (int y = 0; y < fa.top - 1; ++y)
    for (int x = 0; x < a.width; ++x)
      if (probe::is_dark(at(a, x, y)) && x > fa.left) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  EXPECT_NEAR(0.5 * (lo + hi), a.width / 2.0, 4);
}

TEST(Render, AxisLabelsAndFootnoteAreDrawn) {
  Figure bare = basic();
  bare.x.label.clear();
  bare.y.label.clear();
  Figure noted = basic();
  noted.footnote = "run 12 \xC2\xB7 blowfly-lehmann";
  const Image a = render_image(basic()), b = render_image(bare), c = render_image(noted);
  const probe::Frame fa = find_frame(a), fb = find_frame(b);
  ASSERT_TRUE(fa.found);
  ASSERT_TRUE(fb.found);
  EXPECT_LT(fb.left, fa.left);     // no y label: the plot moves left
  EXPECT_GT(fb.bottom, fa.bottom); // no x label: the plot grows down
  // the footnote is grey text at the bottom left, left of the x label
  const Rect foot{0, c.height - 10, 80, c.height};
  auto grey_ink = [](Rgba p) { return p.r < 200 && p.r == p.g && p.g == p.b; };
  EXPECT_GT(count(c, foot, grey_ink), 15);
  EXPECT_EQ(count(c, foot, probe::is_dark), 0); // grey, not the ink colour
  EXPECT_EQ(count(a, foot, grey_ink), 0);
}

TEST(Render, LineColoursArePresent) {
  Figure fig = basic();
  fig.lines.push_back(sine(1, -0.5));
  fig.lines.back().label = "second";
  const Image img = render_image(fig);
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  const int first = count_near(img, f.inside(), series_color(0), 40);
  const int second = count_near(img, f.inside(), series_color(1), 40);
  EXPECT_GT(first, f.width()); // a 2 px wide curve across the plot
  EXPECT_GT(second, f.width() / 2);
  // the legend samples right of the plot
  const Rect legend{f.right + 1, f.top, img.width, f.bottom};
  EXPECT_GT(count_near(img, legend, series_color(0), 40), 5);
  EXPECT_GT(count_near(img, legend, series_color(1), 40), 5);
  EXPECT_GT(count_near(img, legend, Rgba{190, 190, 190, 255}, 0), 20); // legend box
}

TEST(Render, DashedLinesHaveGaps) {
  Figure solid = basic(), dashed = basic();
  dashed.lines[0].dashed = true;
  const Image a = render_image(solid), b = render_image(dashed);
  const probe::Frame f = find_frame(a);
  ASSERT_TRUE(f.found);
  const int na = count_near(a, f.inside(), series_color(0), 40);
  const int nb = count_near(b, f.inside(), series_color(0), 40);
  EXPECT_LT(nb, na * 95 / 100);
  EXPECT_GT(nb, na / 2);
}

Figure clipped_sine() {
  Figure fig = basic();
  fig.lines[0] = sine(0, 10);
  fig.lines[0].label.clear(); // no legend sample in the line colour
  fig.y.min = -1;
  fig.y.max = 1;
  return fig;
}

// line pixels outside the frame, and how far outside at most
std::pair<int, int> line_pixels_outside(const Image &img, const probe::Frame &f) {
  int n = 0, worst = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (probe::near(at(img, x, y), series_color(0), 40)) {
        const int d = std::max({f.left - x, x - f.right, f.top - y, y - f.bottom, 0});
        n += d > 0 ? 1 : 0;
        worst = std::max(worst, d);
      }
  return {n, worst};
}

TEST(Render, DataOutsideFixedAxesIsClippedToThePlot) {
  const Image img = render_image(clipped_sine());
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  EXPECT_GT(count_near(img, f.inside(), series_color(0), 40), 20);
  EXPECT_LE(line_pixels_outside(img, f).second,
            1); // see ScissorStaysInsideTheFrame for the last pixel
}

// Regression (found by this suite): the scissor box is computed
// with floor/ceil of the fractional plot area plus one pixel, so it reaches one pixel row above
// the frame (and a column left of it when the left edge rounds up): a curve leaving a fixed
// y range draws a dot above the frame.
TEST(Render, ScissorStaysInsideTheFrame) {
  const Image img = render_image(clipped_sine());
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(line_pixels_outside(img, f).first, 0);
}

TEST(Render, MarkersWithoutLines) {
  Figure fig = basic();
  fig.lines[0] = Line{};
  fig.lines[0].x = {0.2, 0.5, 0.8};
  fig.lines[0].y = {1, 2, 3};
  fig.lines[0].color = series_color(2);
  fig.lines[0].draw_line = false;
  fig.lines[0].marker = Marker::kSquare;
  fig.lines[0].marker_px = 8;
  const Image img = render_image(fig);
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  const int n = count_near(img, f.inside(), series_color(2), 10);
  EXPECT_GT(n, 3 * 30); // three squares of about 7 x 7 px
  EXPECT_LT(n, 3 * 120);
}

TEST(Render, EqualAspectDrawsACircleRound) {
  Figure fig;
  fig.width_px = 400;
  fig.height_px = 220;
  fig.equal_aspect = true;
  Line c;
  c.color = series_color(0);
  for (int i = 0; i <= 96; ++i) {
    c.x.push_back(2 * std::cos(2 * M_PI * i / 96));
    c.y.push_back(2 * std::sin(2 * M_PI * i / 96));
  }
  fig.lines.push_back(c);
  const Image img = render_image(fig);
  int x0 = img.width, x1 = 0, y0 = img.height, y1 = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (probe::near(at(img, x, y), series_color(0), 40)) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  ASSERT_GT(x1, x0);
  EXPECT_GT(y1 - y0, 80);
  EXPECT_NEAR(x1 - x0, y1 - y0, 3);
}

TEST(Render, DownstrokeBandsShadeThePlotGrey) {
  Figure plain = basic(), banded = basic();
  plain.x.min = banded.x.min = 0;
  plain.x.max = banded.x.max = 1;
  banded.bands.push_back({0.1, 0.4});
  banded.band_label = "downstroke";
  const Image a = render_image(plain), b = render_image(banded);
  const probe::Frame f = find_frame(b);
  ASSERT_TRUE(f.found);
  auto column = [&](double x) { return f.left + 1 + int(std::lround(x * (f.width() - 1))); };
  auto grey = [](Rgba c) {
    return c.r == c.g && c.g == c.b && c.r >= 215 && c.r <= 240 && c.r != 228; // not the grid
  };
  for (double x : {0.17, 0.31}) { // inside the band, off the grid lines (ticks at 0, 0.5, 1)
    const Rect col{column(x), f.top + 1, column(x) + 1, f.bottom};
    EXPECT_GT(count(b, col, grey), f.height() * 8 / 10) << "x = " << x;
    EXPECT_LT(count(a, col, grey), f.height() / 10) << "x = " << x;
  }
  for (double x : {0.06, 0.65, 0.9}) { // outside it: white as without bands
    const Rect col{column(x), f.top + 1, column(x) + 1, f.bottom};
    EXPECT_GT(count(b, col, probe::is_white), f.height() * 8 / 10) << "x = " << x;
  }
  // the legend has a grey patch for it
  EXPECT_GT(count(b, {f.right + 1, f.top, b.width, f.bottom}, grey), 20);
}

TEST(Render, NegativeShadingWhenEnabled) {
  Figure off = basic(), on = basic();
  on.lines[0].shade_negative = true;
  on.lines[0].negative_label = "negative (elastic storage)";
  const Image a = render_image(off), b = render_image(on);
  const probe::Frame f = find_frame(b);
  ASSERT_TRUE(f.found);
  // series colour 0 at alpha 80 over white (anti-aliased line edges come close to it too)
  const Rgba tint{175, 211, 231, 255};
  const int area = f.width() * f.height();
  const int lower_a = count_near(a, f.inside(), tint, 8);
  const int lower_b = count_near(b, f.inside(), tint, 8);
  EXPECT_LT(lower_a, area / 100);
  EXPECT_GT(lower_b, lower_a + area / 20); // the negative half of the sine, about 8 %
  // only where the curve is negative (the right half of the sine)
  const int mid = (f.left + f.right) / 2;
  const Rect left_half{f.left + 1, f.top + 1, mid - 4, f.bottom};
  EXPECT_LE(count_near(b, left_half, tint, 8), count_near(a, left_half, tint, 8) + 2);
  // the legend has an entry for it
  const Rect legend{f.right + 1, f.top, b.width, f.bottom};
  EXPECT_GT(count_near(b, legend, tint, 8), count_near(a, legend, tint, 8) + 20);
}

TEST(Render, FieldWithColourBarDivergingEndsAndMask) {
  const Image img = render_image(field_figure(true));
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  const Rgba blue = colormap(Colormap::kDiverging, 0.5 / 12),
             red = colormap(Colormap::kDiverging, 11.5 / 12);
  // the field: blue on the left (v = -1), red on the right (v = +1)
  const Rect left_strip{f.left + 1, f.top + 1, f.left + 6, f.bottom};
  const Rect right_strip{f.right - 5, f.top + 1, f.right, f.bottom};
  EXPECT_GT(count_near(img, left_strip, blue, 2), 5 * f.height() * 9 / 10);
  EXPECT_GT(count_near(img, right_strip, red, 2), 5 * f.height() * 9 / 10);
  // the colour bar right of the plot has both end colours
  const Rect bar{f.right + 1, f.top, img.width, f.bottom + 1};
  EXPECT_GT(count_near(img, bar, blue, 2), 40);
  EXPECT_GT(count_near(img, bar, red, 2), 40);
  EXPECT_GT(count_near(img, bar, colormap(Colormap::kDiverging, 5.5 / 12), 2), 40);
  // the mask around (1.5, 0.5) is grey, and nowhere else
  const int cx = f.left + 1 + int(std::lround(0.75 * f.width()));
  const int cy = f.top + 1 + int(std::lround(0.5 * f.height()));
  EXPECT_EQ(count_near(img, {cx - 3, cy - 3, cx + 4, cy + 4}, kMaskGrey, 0), 49);
  EXPECT_EQ(count_near(img, {f.left, f.top, f.left + f.width() / 2, f.bottom}, kMaskGrey, 0), 0);
  // about 0.5 x 0.25 of the 2 x 1 plot
  const int grey = count_near(img, f.inside(), kMaskGrey, 0);
  EXPECT_NEAR(double(grey) / (f.width() * f.height()), 0.25 * 0.25, 0.02);
  // without the mask, no grey
  const Image plain = render_image(field_figure(false));
  EXPECT_EQ(count_near(plain, f.inside(), kMaskGrey, 0), 0);
}

TEST(Render, FieldArrowsAreDrawnOutsideTheMask) {
  Figure fig = field_figure(true), plain = field_figure(true);
  Field &fd = *fig.field;
  fd.u.assign(fd.values.size(), 1.0);
  fd.v.assign(fd.values.size(), 0.5);
  fd.arrow_stride = 4;
  const Image a = render_image(plain), b = render_image(fig);
  const probe::Frame f = find_frame(b);
  ASSERT_TRUE(f.found);
  const int dark_a = count(a, f.inside(), probe::is_dark);
  const int dark_b = count(b, f.inside(), probe::is_dark);
  EXPECT_GT(dark_b, dark_a + 50);
}

TEST(Render, NaNFieldValuesAreDrawnLightGrey) {
  Figure fig = field_figure(false);
  fig.field->values[0] = std::nan("");
  for (std::size_t i = 0; i < 5; ++i)
    fig.field->values[i] = std::nan("");
  const Image img = render_image(fig);
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  EXPECT_GT(count_near(img, f.inside(), Rgba{200, 200, 200, 255}, 0), 20);
}

TEST(Render, StableHalfPlaneIsTintedLeftOfZeroOnly) {
  Figure fig;
  fig.width_px = 320;
  fig.height_px = 200;
  fig.zero_lines = true;
  fig.regions.push_back({-kInf, 0, -kInf, kInf, Rgba{0, 158, 115, 28}});
  fig.region_label = "stable";
  Line pts;
  pts.color = series_color(0);
  pts.draw_line = false;
  pts.marker = Marker::kCross;
  pts.x = {-3, -1, 2};
  pts.y = {2, -2, 1};
  fig.lines.push_back(pts);
  const Image img = render_image(fig);
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  // the x = 0 line: the column inside the plot with the most zero-line grey
  int zero = -1, best = 0;
  for (int x = f.left + 1; x < f.right; ++x) {
    const int n = count_near(img, {x, f.top + 1, x + 1, f.bottom}, kZeroLine, 0);
    if (n > best) {
      best = n;
      zero = x;
    }
  }
  ASSERT_GT(best, f.height() / 2);
  auto tinted = [](Rgba c) { return c.g > c.r + 8 && c.g >= c.b; };
  auto grid = [](Rgba c) { return c.r == 228 && c.g == 228 && c.b == 228; };
  int left_columns = 0;
  for (int x = f.left + 1; x < zero - 1; ++x) {
    const Rect col{x, f.top + 1, x + 1, f.bottom};
    if (count(img, col, grid) > f.height() / 2)
      continue; // a vertical grid line
    ++left_columns;
    EXPECT_GT(count(img, col, tinted), f.height() * 8 / 10) << "column " << x - zero;
  }
  EXPECT_GT(left_columns, 20);
  EXPECT_EQ(count(img, {zero + 2, f.top + 1, f.right, f.bottom}, tinted), 0);
  // the legend has a patch in the tint
  EXPECT_GT(count(img, {f.right + 1, f.top, img.width, f.bottom}, tinted), 20);
}

TEST(Render, SizesOutsideTheLimitsAreInvalidInput) {
  for (auto [w, h] :
       {std::pair{10, 10}, std::pair{9000, 100}, std::pair{100, 9000}, std::pair{15, 100},
        std::pair{100, 15}, std::pair{0, 0}, std::pair{-5, 200}, std::pair{kMaxSize_px + 1, 100}}) {
    const Figure fig = basic(w, h);
    expect_invalid_input(fig, "size");
    try {
      render_png(fig);
      ADD_FAILURE() << w << "x" << h << ": render_png did not throw";
    } catch (const SimError &e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput);
    }
  }
}

TEST(Render, SizesAtTheLimitsRender) {
  EXPECT_EQ(render_image(basic(kMinSize_px, kMinSize_px)).width, kMinSize_px);
  EXPECT_EQ(render_image(basic(kMaxSize_px, kMinSize_px)).width, kMaxSize_px);
}

TEST(Render, MalformedFieldsAreInvalidInput) {
  {
    Figure fig = field_figure(false);
    fig.field->values.pop_back();
    expect_invalid_input(fig, "values size");
  }
  {
    Figure fig = field_figure(false);
    fig.field->values.push_back(0);
    expect_invalid_input(fig, "one value too many");
  }
  {
    Figure fig = field_figure(false);
    fig.field->nx = 1;
    fig.field->values.resize(21);
    expect_invalid_input(fig, "nx = 1");
  }
  {
    Figure fig = field_figure(false);
    fig.field->nx = -21;
    expect_invalid_input(fig, "negative nx");
  }
  {
    Figure fig = field_figure(true);
    fig.field->mask.pop_back();
    expect_invalid_input(fig, "mask size");
  }
  {
    Figure fig = field_figure(false);
    fig.field->u.assign(fig.field->values.size(), 1.0);
    expect_invalid_input(fig, "u without v");
  }
  {
    Figure fig = field_figure(false);
    fig.field->x1 = fig.field->x0;
    expect_invalid_input(fig, "empty x range");
  }
  {
    Figure fig = field_figure(false);
    fig.field->y0 = std::nan("");
    expect_invalid_input(fig, "NaN y0");
  }
  // the context is still usable after the errors
  EXPECT_TRUE(render_png(basic()) == render_png(basic()));
}

TEST(Render, EmptyAndNonFiniteDataStillRender) {
  Figure empty;
  empty.width_px = 200;
  empty.height_px = 150;
  EXPECT_TRUE(find_frame(render_image(empty)).found);

  Figure gaps = basic();
  gaps.lines[0].y[10] = std::nan("");
  gaps.lines[0].y[20] = kInf;
  gaps.lines[0].x[30] = -kInf;
  EXPECT_TRUE(find_frame(render_image(gaps)).found);

  Figure all_nan = basic();
  for (double &v : all_nan.lines[0].y)
    v = std::nan("");
  EXPECT_TRUE(find_frame(render_image(all_nan)).found);

  Figure flat = basic(); // y range of zero height
  for (double &v : flat.lines[0].y)
    v = 3;
  const Image img = render_image(flat);
  const probe::Frame f = find_frame(img);
  ASSERT_TRUE(f.found);
  EXPECT_GT(count(img, f.inside(), bluish), f.width() / 2);

  Figure mismatched = basic(); // x and y of different lengths: the shorter one counts
  mismatched.lines[0].x.resize(10);
  EXPECT_TRUE(find_frame(render_image(mismatched)).found);
}

TEST(Render, NaNBreaksTheLine) {
  Figure whole = basic(), broken = basic();
  whole.x.min = broken.x.min = 0;
  whole.x.max = broken.x.max = 1;
  whole.lines[0].y.assign(whole.lines[0].y.size(), 0.0);
  broken.lines[0].y.assign(broken.lines[0].y.size(), 0.0);
  for (int i = 28; i <= 36; ++i)
    broken.lines[0].y[std::size_t(i)] = std::nan("");
  whole.lines[0].label.clear();
  broken.lines[0].label.clear();
  whole.zero_lines = broken.zero_lines = false;
  const Image a = render_image(whole), b = render_image(broken);
  const probe::Frame f = find_frame(a);
  ASSERT_TRUE(f.found);
  const int mid = f.left + 1 + f.width() / 2;
  const Rect gap{mid - 3, f.top + 1, mid + 4, f.bottom};
  EXPECT_GT(count(a, gap, bluish), 5);
  EXPECT_EQ(count(b, gap, bluish), 0);
}

} // namespace
} // namespace wb::render

namespace wb::render {
namespace {

// M4 aggregation (a dense line drawn through each pixel column's first, lowest, highest and
// last point) draws the pixels of the full line: a noisy 20,000-point signal on a 600 px wide
// plot, aggregated and not (measured: mean difference 0.11 of 255 per channel)
TEST(Render, AggregatedDenseLineDrawsTheSamePixels) {
  Figure fig;
  fig.width_px = 600;
  fig.height_px = 300;
  fig.x.min = 0;
  fig.x.max = 1;
  fig.y.min = -2;
  fig.y.max = 2;
  Line ln;
  ln.color = series_color(0);
  for (int i = 0; i < 20000; ++i) {
    const double t = i / 20000.0;
    ln.x.push_back(t);
    ln.y.push_back(std::sin(2 * M_PI * 3 * t) + 0.6 * std::sin(2 * M_PI * 611 * t) +
                   0.2 * std::sin(2 * M_PI * 4999 * t));
  }
  fig.lines.push_back(ln);
  const Image aggregated = render_image(fig);
  fig.lines[0].aggregate = false;
  const Image every_point = render_image(fig);
  const probe::Comparison c = probe::compare(aggregated, every_point);
  ASSERT_TRUE(c.same_size);
  EXPECT_LT(c.mean_abs, 0.5) << "mean |difference| per channel";
  EXPECT_LT(c.fraction_over, 0.002) << "pixels differing by more than 48";
  // and it is not vacuous: the line covers a good part of the plot
  long coloured = 0;
  for (int y = 0; y < aggregated.height; ++y)
    for (int x = 0; x < aggregated.width; ++x)
      coloured += probe::distance(probe::at(aggregated, x, y), series_color(0)) < 60 ? 1 : 0;
  EXPECT_GT(coloured, 20000);
}

} // namespace
} // namespace wb::render

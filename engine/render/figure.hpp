#pragma once
// A plot as plain data: axes, layers and legend. The plot kinds (render/plots.hpp) build
// Figures; the renderer (render/renderer.hpp) draws them. Coordinates are data units; text is
// UTF-8 and carries its units ("time (t/T)", "force (mN)").
#include "render/color.hpp"

#include <optional>
#include <string>
#include <vector>

namespace wb::render {

struct Axis {
  std::string label;              // with unit
  std::optional<double> min, max; // automatic from the data when empty
  bool integer_ticks = false;     // e.g. blade count on a sweep axis
};

enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond, kCross };

struct Line {
  std::vector<double> x, y; // NaN in y breaks the line
  std::string label;        // legend text; empty: not in the legend
  Rgba color;
  float width_px = 2.0f;
  bool dashed = false;
  Marker marker = Marker::kNone;
  float marker_px = 7.0f;
  bool draw_line = true;
  // more than 4 points per pixel column are aggregated to each column's first, lowest,
  // highest and last point (M4, renderer.cpp), which draws the same pixels; false: every point
  bool aggregate = true;
  // shade the area between the curve and y = 0 where y < 0 (negative power = elastic storage)
  bool shade_negative = false;
  std::string negative_label; // legend text of that shading
};

// a vertical band over [x0, x1] across the plot height (downstroke)
struct Band {
  double x0 = 0, x1 = 0;
};

// a filled axis-aligned region in data units (stable half plane); open sides via +-inf
struct Region {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  Rgba color;
};

// a scalar field on a regular nx x ny grid over [x0, x1] x [y0, y1], node values row-major
// (value(i, j) = values[j * nx + i], i along x); drawn as filled contours of its bilinear
// interpolant with `levels` colour classes, and a colour bar
struct Field {
  int nx = 0, ny = 0;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  std::vector<double> values;
  Colormap map = Colormap::kViridis;
  int levels = 12;
  std::optional<double> vmin, vmax; // colour range; automatic (symmetric for kDiverging)
  std::string colorbar_label;       // with unit
  std::vector<unsigned char> mask;  // optional, nx * ny, nonzero inside a body (drawn grey)
  // optional velocity arrows on the same grid, drawn every `arrow_stride` nodes
  std::vector<double> u, v;
  int arrow_stride = 8;
};

// straight segments (wing chords of a stroboscopic diagram), with a dot at the first end
struct Segments {
  std::vector<double> x0, y0, x1, y1;
  Rgba color;
  float width_px = 1.5f;
  bool dot_at_start = true;
  std::string label;
};

struct Annotation {
  double x = 0, y = 0; // data units
  std::string text;
};

struct Figure {
  int width_px = 1200, height_px = 800;
  std::string title;
  Axis x, y;
  bool equal_aspect = false; // one data unit is as long on both axes (stroke diagrams)
  std::vector<Band> bands;
  std::string band_label; // legend text of the bands ("downstroke")
  std::vector<Region> regions;
  std::string region_label;
  std::optional<Field> field;
  std::vector<Line> lines;
  std::vector<Segments> segments;
  std::vector<Annotation> annotations;
  bool zero_lines = false; // draw x = 0 and y = 0 in the plot
  std::string footnote;    // small text under the plot (source, run id)
};

} // namespace wb::render

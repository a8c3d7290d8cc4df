#pragma once
// The plot kinds of wingbeat, built from plain data (no JSON): each returns a Figure with
// axes, ticks, labels with units, a title and a legend. Units that take SI prefixes are
// rescaled (N -> mN, W -> mW) so that tick labels stay short.
#include "render/figure.hpp"

#include <complex>
#include <string>
#include <utility>
#include <vector>

namespace wb::render {

struct Curve {
  std::string label;
  std::vector<double> y; // one value per sample of one cycle
  bool dashed = false;
  bool shade_negative = false; // negative power shaded as elastic storage
  std::string negative_label;
};

// time series over `cycles` repetitions of one periodic cycle, x in t/T
struct CyclePlot {
  std::string title, quantity, unit; // y axis: "force", "N"
  std::vector<double> t_over_T;      // samples of one cycle in [0, 1)
  std::vector<Curve> curves;
  std::vector<std::pair<double, double>> downstroke; // intervals of t/T within one cycle
  int cycles = 1;
  // false: t_over_T spans several cycles of a non-periodic record (a disturbance): drawn once
  // over its own range, not repeated or closed; `marks` are intervals of t/T shaded and
  // labelled mark_label (the impulse) instead of the downstroke
  bool periodic = true;
  std::vector<std::pair<double, double>> marks;
  std::string mark_label;
  bool zero_line = true; // false: the y range follows the data (a ratio near 1)
  std::string footnote;
  int width_px = 1200, height_px = 800;
};
Figure cycle_plot(const CyclePlot &p);

struct SweepGroup {
  std::string label; // "blades = 10"; empty for a single line
  std::vector<double> x, y;
};
struct SweepPlot {
  std::string title, x_label, quantity, unit;
  std::vector<SweepGroup> groups;
  bool integer_x = false;
  std::string footnote;
  int width_px = 1200, height_px = 800;
};
Figure sweep_plot(const SweepPlot &p);

struct EigenPlot {
  std::string title, unit = "1/s"; // axes "Re(lambda) (unit)", "Im(lambda) (unit)"
  std::vector<std::complex<double>> values;
  std::vector<std::string> labels; // optional, one per value
  // optional loci: each a sequence of eigenvalues as a parameter varies (seed 001 Fig. 3)
  std::vector<std::pair<std::string, std::vector<std::complex<double>>>> loci;
  std::string footnote;
  int width_px = 1200, height_px = 800;
};
Figure eigen_plot(const EigenPlot &p);

struct MapPlot {
  std::string title, x_label, y_label;
  Field field; // colormap, levels, colour bar label, mask and arrows inside
  bool equal_aspect = false;
  std::string footnote;
  int width_px = 1200, height_px = 800;
};
Figure map_plot(const MapPlot &p);

// wing tip path and chord lines in the stroke plane, seen from the side of the stroke:
// x = stroke position along the stroke plane, y = deviation, both in the same length unit;
// chords start at the leading edge (dot) and end at the trailing edge
struct StrokePlot {
  std::string title, length_unit = "mm";
  std::vector<double> tip_x, tip_y;
  std::vector<double> le_x, le_y, te_x, te_y; // stroboscopic chords (downstroke first half)
  std::vector<bool> chord_downstroke;         // one per chord
  std::string upstroke_note;                  // appended to the upstroke legend entry
  std::string footnote;
  int width_px = 1200, height_px = 800;
};
Figure stroke_plot(const StrokePlot &p);

} // namespace wb::render
